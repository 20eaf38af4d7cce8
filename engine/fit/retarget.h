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
  int shape_frames = 30;            // frames for the shape fit (spread over the given clips)
  int shape_iterations = 200;       // LM iterations of the shape fit
  int frame_iterations = 50;        // LM iterations per frame (shape fixed)
  double pose_prior_weight = 1e-4;  // rad^-2, against m^2 joint residuals
  // Spine and neck (JointFitOptions): a 30-degree bend of one joint costs as much as a 1.6 cm
  // joint residual, and each axis-angle component beyond 35 degrees is held back.
  double spine_prior_weight = 1e-3;
  double spine_limit = 35 * 3.14159265358979323846 / 180;
  double shape_prior_weight = 1e-4;  // per beta^2 and frame
  double refit_error = 0.04;  // metres: a frame whose mean joint error exceeds this is re-solved
  Status validate() const;
};

// Joint positions of a clip for the correspondences of its skeleton family. The skeleton's
// torso is first scaled to the body's proportions: its spine and neck offsets (pelvis to head,
// and the offsets of the joints hanging from that chain, such as the clavicles) by
// torso_scale = (body torso / body leg) / (skeleton torso / skeleton leg), torso = pelvis to
// head along the chain, leg = hip - knee - ankle, so skeletons whose torso is short or long for
// their legs (cgspeed's MotionBuilder files) are not folded into the body's longer spine.
struct RetargetTargets {
  std::vector<JointCorrespondence> pairs;
  std::string family;                                // the skeleton family matched
  double torso_scale = 1;                            // applied to the skeleton's torso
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

// How far the spine and neck bend: per joint (spine1, spine2, spine3, neck), percentiles of
// the rotation angle from rest over the given poses, in degrees.
struct SpineBendStats {
  std::string joint;
  double p50 = 0, p95 = 0, max = 0;  // degrees
  double share_over = 0;             // share of poses bent beyond `limit_degrees`
};
std::vector<SpineBendStats> spineBendStats(const std::vector<BodyPose>& poses,
                                           double limit_degrees = 35);

}  // namespace mojo::engine
