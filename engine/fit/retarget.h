// Retargeting a skeleton clip onto a body model, as `mojo fit` and `mojo prepare` do it: the
// clip's joint positions (model frame: Y up, metres) for the skeleton-to-body correspondences,
// one body shape fitted to frames spread over one or more clips of the same skeleton, then every
// frame's pose with that shape, warm-started from the previous frame (the analytic solver for the
// built-in body). The first frame starts from a torso alignment (Kabsch), and any frame whose
// warm start lands far from its targets is re-solved from that alignment too.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/fit/joint_fit.h"
#include "engine/io/error.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

struct RetargetOptions {
  int shape_frames = 30;             // frames for the shape fit (spread over the given clips)
  int shape_iterations = 200;        // LM iterations of the shape fit
  int frame_iterations = 50;         // LM iterations per frame (shape fixed)
  double pose_prior_weight = 1e-4;   // rad^-2, against m^2 joint residuals
  double shape_prior_weight = 1e-4;  // per beta^2 and frame
  double refit_error = 0.04;  // metres: a frame whose mean joint error exceeds this is re-solved
  Status validate() const;
};

// Joint positions of a clip for the correspondences of its skeleton family.
struct RetargetTargets {
  std::vector<JointCorrespondence> pairs;
  std::string family;                                // the skeleton family matched
  std::vector<std::vector<Eigen::Vector3d>> frames;  // [F][C] model frame (Y up), metres
};
Expected<RetargetTargets> retargetTargets(const Clip& clip, const BodyModel& model);

// A text that is equal for skeletons with the same joints and bone lengths (to 0.1 mm): clips of
// one performer's skeleton share one fitted shape.
std::string skeletonSignature(const Skeleton& skeleton);

// The pose (translation, global orientation; other joints at rest) that best aligns the shaped
// rest body's torso and hip correspondences with one frame's targets (Kabsch).
BodyPose alignedRestPose(const BodyModel& model, const std::vector<JointCorrespondence>& pairs,
                         const std::vector<Eigen::Vector3d>& targets,
                         const std::vector<double>& betas);

// One shape for every clip in `clips` (which must share their correspondences): the window fit on
// `options.shape_frames` frames taken evenly across the clips.
Expected<std::vector<double>> fitRetargetShape(const BodyModel& model,
                                               const std::vector<const RetargetTargets*>& clips,
                                               const RetargetOptions& options = {});

struct RetargetResult {
  std::vector<double> betas;
  std::vector<BodyPose> poses;                          // [F]
  std::vector<double> joint_errors;                     // [F * C] metres
  double mean_error = 0, p95_error = 0, max_error = 0;  // metres
  int refits = 0;                                       // frames re-solved from an alignment
};

// Every frame's pose with `betas` fixed.
Expected<RetargetResult> retargetFrames(const BodyModel& model, const RetargetTargets& targets,
                                        const std::vector<double>& betas,
                                        const RetargetOptions& options = {});

}  // namespace mojo::engine
