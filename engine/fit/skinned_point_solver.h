// Levenberg-Marquardt over the pose of a body model: residuals are points carried by linear blend
// skinning (surface markers, or joints as points skinned to their own joint), optionally with
// pose-corrective offsets (SMPL family), with analytic Jacobians, plus per-joint Gaussian priors
// and soft joint-angle limits. With correctives every joint whose correctives move a point is
// one of its columns (exact Jacobian: the same optimum as Ceres' automatic differentiation). The
// normal equations are accumulated block by block (each point touches only its kinematic chain) and
// solved densely over the active parameters, with no allocation per iteration. Shape is fixed.
// Shared by marker fitting (projection) and per-frame retargeting.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/io/error.h"

namespace mojo::engine {

// One residual point: its rest position (shaped body, metres), its skinning weights (joint,
// weight), its target (model frame, metres) and a residual scale.
struct SkinnedPoint {
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
  std::vector<std::pair<int, double>> weights;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double scale = 1.0;  // the residual is scale * (posed - target)
  // Pose correctives of the point (SMPL family): [3, 9 (J - 1)] row-major, its vertex's rows of
  // posedirs; the rest position becomes rest + corrective * vec(R_j - I)_{j >= 1}. Empty: none.
  std::vector<double> corrective;
};

// Quadratic terms on one joint's axis-angle theta (radians):
//   (theta - mean)^T precision (theta - mean)
//   + limit_weight * sum_k (max(0, theta_k - upper_k)^2 + max(0, lower_k - theta_k)^2)
//   + angle_limit_weight * max(0, |theta| - angle_limit)^2   (a cone: the rotation's angle).
struct JointPriorTerm {
  Eigen::Matrix3d precision = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(-1e9), upper = Eigen::Vector3d::Constant(1e9);
  double limit_weight = 0;
  double angle_limit = 0;         // radians
  double angle_limit_weight = 0;  // 0: no angle limit
};

struct SkinnedPointProblem {
  const BodyModel* model = nullptr;
  std::vector<Eigen::Vector3d> rest_joints;  // [J] of the shaped body, metres
  std::vector<SkinnedPoint> points;
  std::vector<int> stage_of;           // [J] the first stage (0, 1, 2) fitting joint j; 3 = fixed
  std::vector<JointPriorTerm> priors;  // [J] (joint 0's is ignored: global orientation is free)
  int stage_iterations[3] = {20, 40, 20};
  double function_tolerance = 1e-8;
};

struct SkinnedPointResult {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  std::vector<double> axis_angles;  // [3 J]
  double cost = 0;                  // final objective (m^2 + prior)
  int iterations = 0;
  bool converged = false;
};

// Starts from `translation` and `axis_angles` [3 J]; returns the fitted values. The translation
// is fitted in every stage.
Expected<SkinnedPointResult> solveSkinnedPoints(const SkinnedPointProblem& problem,
                                                const Eigen::Vector3d& translation,
                                                const std::vector<double>& axis_angles);

}  // namespace mojo::engine
