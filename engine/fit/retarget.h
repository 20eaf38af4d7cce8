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
  // Per frame, a cone limit on each spine and neck joint's rotation angle (JointFitOptions::
  // spine_angle_limit) unless the source's own spine bends at least 35 degrees in that frame
  // (RetargetTargets::source_spine_bend); 0 = none.
  double spine_angle_limit = 34 * 3.14159265358979323846 / 180;
  double shape_prior_weight = 1e-4;  // per beta^2 and frame
  double refit_error = 0.04;  // metres: a frame whose mean joint error exceeds this is re-solved
  double scale_prior_weight = 1e-3;  // on (bone-group scale - 1)^2 per shape-fit frame
  Status validate() const;
};

// The groups of source-skeleton bones whose lengths retargeting fits to the body's
// proportions (see RetargetTargets): the torso (the spine and neck from the pelvis to the head,
// and the joints hanging from that chain, such as the clavicles), upper arms, forearms, thighs,
// shanks and the hip width (pelvis to hip joints); left and right share a scale.
enum RetargetBoneGroup { kTorsoBones, kUpperArms, kForearms, kThighs, kShanks, kHipWidth };
constexpr int kRetargetBoneGroups = 6;
const char* retargetBoneGroupName(int group);

// Joint positions of a clip for the correspondences of its skeleton family, with the source's
// bone groups scaled: frames = unscaled + sum_g (scales_g - 1) * parts_g, where parts_g holds
// each joint's displacement by the bones of group g among its ancestors (positions are linear
// in the bone lengths), so the scales are fitted with the shape (fitRetargetShape) without
// forward kinematics again. The scales start at 1, the torso's at the body's torso/leg
// proportion over the skeleton's (cgspeed's MotionBuilder torsos are short for their legs).
struct RetargetTargets {
  std::vector<JointCorrespondence> pairs;
  std::string family;  // the skeleton family matched
  std::vector<double> scales = std::vector<double>(kRetargetBoneGroups, 1.0);
  std::vector<std::vector<Eigen::Vector3d>> frames;    // [F][C] model frame (Y up), metres
  std::vector<std::vector<Eigen::Vector3d>> unscaled;  // [F][C]
  std::vector<std::vector<std::vector<Eigen::Vector3d>>> parts;  // [F][C][G]
  // [F] degrees: how far the source's own spine and neck bend from its rest pose (the angle
  // of the composed local rotations of the joints between its pelvis and head joints).
  std::vector<double> source_spine_bend;
  // Sets the scales and recomputes frames.
  void setScales(const std::vector<double>& scales);
};
Expected<RetargetTargets> retargetTargets(const Clip& clip, const BodyModel& model);

// A text that is equal for skeletons with the same joints and bone lengths (to 1 mm; the root's
// offset, which some files use for the take's start position, is ignored): clips of one
// performer's skeleton share one fitted shape.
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

// The shape and the bone-group scales of one performer, fitted together on frames of all its
// clips; every clip's scales are set to the result.
struct RetargetShape {
  std::vector<double> betas;
  std::vector<double> scales;  // [kRetargetBoneGroups]
  double mean_error = 0;       // metres, on the shape fit's frames
};
Expected<RetargetShape> fitRetargetShapeAndScales(const BodyModel& model,
                                                  const std::vector<RetargetTargets*>& clips,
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
  double share_over = 0;  // share of poses bent beyond `limit_degrees` while the source's own
                          // spine bends less than that (source_bends [F] degrees, if given)
};
std::vector<SpineBendStats> spineBendStats(const std::vector<BodyPose>& poses,
                                           const std::vector<double>& source_bends = {},
                                           double limit_degrees = 35);

}  // namespace mojo::engine
