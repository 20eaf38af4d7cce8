#include "engine/fit/marker_fit.h"

#include <ceres/ceres.h>

#include <cmath>

#include "engine/body/body_model_eval.h"

namespace mojo::engine {
namespace {

// Residuals: 3 per marker, fitted minus target (metres). Parameters: translation [3], global
// orientation [3], body joints 1..21 [63], hand joints [3 H]; the other joints stay as in `base`.
struct MarkerResidual {
  const BodyModel* model;
  const std::vector<int>* ids;
  const std::vector<Eigen::Vector3d>* targets;
  const std::vector<int>* hands;
  const BodyPose* base;

  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const int J = model->numJoints();
    std::vector<T> pose(3 * J);
    for (int k = 0; k < 3 * J; ++k) pose[k] = T(base->axis_angles[k]);
    for (int k = 0; k < 3; ++k) pose[k] = params[1][k];
    const int body_joints = std::min(21, J - 1);
    for (int k = 0; k < 3 * body_joints; ++k) pose[3 + k] = params[2][k];
    for (std::size_t h = 0; h < hands->size(); ++h) {
      for (int k = 0; k < 3; ++k) pose[3 * (*hands)[h] + k] = params[3][3 * h + k];
    }
    std::vector<T> betas(base->betas.size());
    for (std::size_t s = 0; s < betas.size(); ++s) betas[s] = T(base->betas[s]);
    const int n = static_cast<int>(ids->size());
    std::vector<T> points(3 * n);
    evaluateBodyPoints<T>(*model, params[0], pose.data(), betas.data(),
                          static_cast<int>(betas.size()), ids->data(), n, points.data(), nullptr);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) residuals[3 * i + k] = points[3 * i + k] - T((*targets)[i][k]);
    }
    return true;
  }
};

// sqrt(weight) * x: a Gaussian prior at zero, with its constant Jacobian.
class PriorCost : public ceres::CostFunction {
 public:
  PriorCost(int size, double weight) : scale_(std::sqrt(weight)) {
    set_num_residuals(size);
    mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int n = num_residuals();
    for (int i = 0; i < n; ++i) residuals[i] = scale_ * x[0][i];
    if (jacobians && jacobians[0]) {
      for (int i = 0; i < n * n; ++i) jacobians[0][i] = 0.0;
      for (int i = 0; i < n; ++i) jacobians[0][i * n + i] = scale_;
    }
    return true;
  }

 private:
  double scale_;
};

}  // namespace

Status MarkerFitOptions::validate() const {
  if (!(pose_prior_weight >= 0) || !(hand_prior_weight >= 0))
    return Error("fit options: prior weights must be >= 0");
  for (int it : stage_iterations) {
    if (it < 0 || it > 10000) return Error("fit options: stage iterations must be 0 to 10000");
  }
  if (!(function_tolerance > 0)) return Error("fit options: function_tolerance must be positive");
  return Status::Ok();
}

std::vector<int> handJoints(const BodyModel& model) {
  std::vector<int> out;
  const int J = model.numJoints();
  if (model.kind() == BodyKind::kBuiltin || (J > 22 && model.leftHandFirstJoint() < 0 && J <= 30)) {
    for (int j = 22; j < J; ++j) out.push_back(j);
  } else if (model.leftHandFirstJoint() >= 0) {
    for (int j = 0; j < 15; ++j) out.push_back(model.leftHandFirstJoint() + j);
    for (int j = 0; j < 15; ++j) out.push_back(model.rightHandFirstJoint() + j);
  }
  return out;
}

Expected<MarkerFitResult> fitMarkers(const BodyModel& model, const MarkerLayout& layout,
                                     const std::vector<Eigen::Vector3d>& targets,
                                     const BodyPose& init, const MarkerFitOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(model.checkPose(init));
  MOJO_RETURN_IF_ERROR(layout.validateFor(model));
  if (static_cast<int>(targets.size()) != layout.size()) {
    return Error("fit: " + std::to_string(targets.size()) + " marker positions, the layout '" +
                 layout.name + "' has " + std::to_string(layout.size()));
  }
  for (int i = 0; i < layout.size(); ++i) {
    if (!targets[i].allFinite())
      return Error("fit: marker '" + layout.names[i] + "' is not finite");
  }
  if (model.numJoints() < 22) return Error("fit: the body model needs the 22 SMPL body joints");

  const std::vector<int> hands = handJoints(model);
  std::vector<double> t(init.translation.data(), init.translation.data() + 3);
  std::vector<double> global(init.axis_angles.begin(), init.axis_angles.begin() + 3);
  std::vector<double> body(init.axis_angles.begin() + 3, init.axis_angles.begin() + 66);
  std::vector<double> hand(std::max<std::size_t>(3, 3 * hands.size()), 0.0);
  for (std::size_t h = 0; h < hands.size(); ++h) {
    for (int k = 0; k < 3; ++k) hand[3 * h + k] = init.axis_angles[3 * hands[h] + k];
  }
  std::vector<int> ids = layout.vertex_ids;
  MarkerResidual functor{&model, &ids, &targets, &hands, &init};

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  auto* cost =
      new ceres::DynamicAutoDiffCostFunction<MarkerResidual, 8>(new MarkerResidual(functor));
  for (int size : {3, 3, 63, static_cast<int>(hand.size())}) cost->AddParameterBlock(size);
  cost->SetNumResiduals(3 * layout.size());
  problem.AddResidualBlock(cost, nullptr, {t.data(), global.data(), body.data(), hand.data()});
  if (options.pose_prior_weight > 0)
    problem.AddResidualBlock(new PriorCost(63, options.pose_prior_weight), nullptr, body.data());
  if (options.hand_prior_weight > 0 && !hands.empty()) {
    problem.AddResidualBlock(
        new PriorCost(static_cast<int>(hand.size()), options.hand_prior_weight), nullptr,
        hand.data());
  }

  MarkerFitResult result;
  bool last_converged = true;
  for (int stage = 0; stage < 3; ++stage) {
    if (options.stage_iterations[stage] == 0) continue;
    if (stage == 2 && hands.empty()) continue;
    stage >= 1 ? problem.SetParameterBlockVariable(body.data())
               : problem.SetParameterBlockConstant(body.data());
    stage >= 2 ? problem.SetParameterBlockVariable(hand.data())
               : problem.SetParameterBlockConstant(hand.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.stage_iterations[stage];
    so.function_tolerance = options.function_tolerance;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-12;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (summary.termination_type == ceres::FAILURE) {
      return Error("fit: the solver failed in stage " + std::to_string(stage + 1) + ": " +
                   summary.message);
    }
    result.iterations += static_cast<int>(summary.iterations.size());
    last_converged = summary.termination_type == ceres::CONVERGENCE;
  }
  result.converged = last_converged;
  result.pose = init;
  result.pose.translation = Eigen::Vector3d(t[0], t[1], t[2]);
  for (int k = 0; k < 3; ++k) result.pose.axis_angles[k] = global[k];
  for (int k = 0; k < 63; ++k) result.pose.axis_angles[3 + k] = body[k];
  for (std::size_t h = 0; h < hands.size(); ++h) {
    for (int k = 0; k < 3; ++k) result.pose.axis_angles[3 * hands[h] + k] = hand[3 * h + k];
  }
  MOJO_ASSIGN_OR_RETURN(auto fitted, model.evaluateSubset(result.pose, layout.vertex_ids));
  double sum = 0;
  for (int i = 0; i < layout.size(); ++i) {
    double e = (fitted.vertices[i] - targets[i]).norm();
    result.marker_errors.push_back(e);
    sum += e * e;
  }
  result.rmse = std::sqrt(sum / layout.size());
  return result;
}

}  // namespace mojo::engine
