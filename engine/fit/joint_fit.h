// Fitting a body model to joint positions: retargeting skeleton mocap onto a body (to make MOJO
// training data) and estimating one body shape from a window of frames. Ceres Levenberg-Marquardt
// with automatic differentiation; joint positions in the body model's frame (metres, Y up).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/io/error.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

// A skeleton joint that corresponds to a body joint, or to a body point that is an affine
// combination of body joints moving rigidly with one of them (`carrier`): points along the
// spine for skeletons whose spine is divided differently from the body's, and the pelvis of
// skeletons whose pelvis joint sits at another height above the hips.
struct JointCorrespondence {
  int skeleton_joint = -1;
  int body_joint = -1;  // the body joint it stands for
  double weight = 1.0;
  std::vector<std::pair<int, double>>
      blend;                 // (body joint, coefficient), sum 1; empty = body_joint
  int carrier = -1;          // with blend: the joint whose rotation carries the point
  bool spine_point = false;  // a skeleton spine or neck joint placed along the body's spine

  // A skeleton joint matched to the body joint itself.
  static JointCorrespondence joint(int skeleton_joint, int body_joint, double weight = 1.0) {
    JointCorrespondence c;
    c.skeleton_joint = skeleton_joint, c.body_joint = body_joint, c.weight = weight;
    return c;
  }
};

// The body point of a correspondence, from the body's joint positions (rest or posed).
Eigen::Vector3d correspondencePoint(const JointCorrespondence& pair,
                                    const std::vector<Eigen::Vector3d>& joints);

// The correspondence of a mocap skeleton to the 22 SMPL body joints, by skeleton family (CMU
// MotionBuilder / HDM05 BVH, Acclaim ASF, Daz), else by name matching (Hips/UpperLeg_L/
// LowerArm_R/...). `family` receives the family's name. Errors when fewer than 12 joints match.
// Spine and neck: every skeleton joint between the pelvis and head correspondences is matched
// to the point at the same fraction of the chain's length on the body's pelvis - spine1 -
// spine2 - spine3 - neck - head chain, so skeletons that divide the spine differently from the
// body (CMU's Spine/Spine1 sit lower than SMPL's spine3) do not fold it.
Expected<std::vector<JointCorrespondence>> bodyCorrespondence(const Skeleton& skeleton,
                                                              const BodyModel& model,
                                                              std::string* family = nullptr);

struct JointFitOptions {
  double pose_prior_weight = 1e-4;  // on |theta|^2 of joints 1.. (rad^2 vs m^2 residuals)
  // Spine and neck (spine1, spine2, spine3, neck): a stronger |theta|^2 prior, which spreads a
  // bend over the four joints rather than folding one, and a soft limit on each axis-angle
  // component beyond spine_limit radians (0 = none).
  double spine_prior_weight = 0;
  double spine_limit = 0;
  double spine_limit_weight = 0.1;
  // A cone limit on the rotation angle of each spine and neck joint (fitJointsFrame on bodies
  // without pose correctives, the analytic path; the Ceres window fit ignores it): weight
  // (rad^-2 against m^2) times the squared angle beyond spine_angle_limit radians (0 = none).
  double spine_angle_limit = 0;
  double spine_angle_limit_weight = 10;
  double shape_prior_weight = 1e-4;  // on |beta|^2 (standard-deviation units)
  int max_iterations = 100;
  bool fit_shape = true;      // false: keep `betas` fixed (per-frame fits after a shape fit)
  std::vector<double> betas;  // the starting (or fixed) shape; empty = the mean
  Status validate() const;
};

// Targets that depend linearly on scales of groups of the source skeleton's bones (retargeting
// fits the skeleton's proportions to the body's): target(f, c) = targets[f][c] +
// sum_g d_g * parts[f][c][g] with d_g = scale_g - 1, fitted with the shape under a prior
// prior_weight * d_g^2 per frame, each d_g within [min_delta, max_delta].
struct ScaledTargets {
  std::vector<std::vector<std::vector<Eigen::Vector3d>>> parts;  // [F][C][G] metres
  std::vector<double> start;                                     // [G] starting d_g (empty: 0)
  double prior_weight = 1e-3;
  double min_delta = -0.4, max_delta = 0.7;
};

struct JointFitResult {
  std::vector<double> betas;
  std::vector<double> scale_deltas;      // [G] d_g, with ScaledTargets
  std::vector<BodyPose> poses;           // one per frame
  std::vector<double> joint_errors;      // [frames * correspondences] metres
  double mean_error = 0, p95_error = 0;  // metres
};

// One shared shape and per-frame poses fitted to targets[f][c] (the positions of
// correspondence c in frame f). `init` gives the starting poses (empty: rest pose at each
// frame's first target); the shape starts at the mean.
Expected<JointFitResult> fitJointsWindow(const BodyModel& model,
                                         const std::vector<JointCorrespondence>& pairs,
                                         const std::vector<std::vector<Eigen::Vector3d>>& targets,
                                         const std::vector<BodyPose>& init = {},
                                         const JointFitOptions& options = {},
                                         const ScaledTargets* scaled = nullptr);

// One frame's pose with the shape fixed (init.betas), warm-started from `init`: the analytic
// solver (skinned_point_solver.h) for models without pose correctives, else the Ceres window fit
// with fit_shape off. `targets[c]` is the position of correspondence c (model frame, metres).
Expected<JointFitResult> fitJointsFrame(const BodyModel& model,
                                        const std::vector<JointCorrespondence>& pairs,
                                        const std::vector<Eigen::Vector3d>& targets,
                                        const BodyPose& init, const JointFitOptions& options = {});

}  // namespace mojo::engine
