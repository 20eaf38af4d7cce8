#include "engine/fit/marker_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <memory>

#include "engine/body/body_model_eval.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/fit/pose_prior.h"
#include "engine/metrics/body_penetration.h"
#include "engine/util/fit_option_tables.h"
#include "engine/util/thread_pool.h"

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

// Gaussian and limit terms of a block of joints for the Ceres path: per joint L^T (theta - mean)
// with precision = L L^T, then sqrt(limit_weight) * (distance outside the limits) per component.
struct PriorBlockResidual {
  std::vector<JointPriorTerm> terms;  // one per joint of the block
  std::vector<Eigen::Matrix3d> lt;    // L^T per joint

  explicit PriorBlockResidual(std::vector<JointPriorTerm> t) : terms(std::move(t)) {
    for (const auto& term : terms) {
      Eigen::LLT<Eigen::Matrix3d> llt(term.precision + 1e-300 * Eigen::Matrix3d::Identity());
      lt.push_back(term.precision.isZero() ? Eigen::Matrix3d::Zero()
                                           : Eigen::Matrix3d(llt.matrixU()));
    }
  }
  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    const T* theta_all = params[0];
    for (std::size_t j = 0; j < terms.size(); ++j) {
      const T* theta = theta_all + 3 * j;
      const JointPriorTerm& term = terms[j];
      T* out = r + 6 * j;
      T e[3];
      for (int k = 0; k < 3; ++k) e[k] = theta[k] - T(term.mean[k]);
      for (int a = 0; a < 3; ++a)
        out[a] = T(lt[j](a, 0)) * e[0] + T(lt[j](a, 1)) * e[1] + T(lt[j](a, 2)) * e[2];
      const double s = std::sqrt(term.limit_weight);
      for (int k = 0; k < 3; ++k) {
        if (theta[k] > T(term.upper[k])) {
          out[3 + k] = T(s) * (theta[k] - T(term.upper[k]));
        } else if (theta[k] < T(term.lower[k])) {
          out[3 + k] = T(s) * (theta[k] - T(term.lower[k]));
        } else {
          out[3 + k] = T(0.0);
        }
      }
    }
    return true;
  }
};

ceres::CostFunction* priorBlockCost(std::vector<JointPriorTerm> terms) {
  const int n = static_cast<int>(terms.size());
  auto* cost = new ceres::DynamicAutoDiffCostFunction<PriorBlockResidual, 8>(
      new PriorBlockResidual(std::move(terms)));
  cost->AddParameterBlock(3 * n);
  cost->SetNumResiduals(6 * n);
  return cost;
}

// The per-joint prior terms of a fit: the learned prior when given, else isotropic at zero.
std::vector<JointPriorTerm> priorTerms(const BodyModel& model, const MarkerFitOptions& options,
                                       const std::vector<int>& hands) {
  const int J = model.numJoints();
  std::vector<double> weight(J, 0.0);
  std::vector<int> body;
  for (int j = 1; j <= 21 && j < J; ++j) weight[j] = options.pose_prior_weight, body.push_back(j);
  for (int h : hands) weight[h] = options.hand_prior_weight;
  std::vector<JointPriorTerm> terms = isotropicPriorTerms(J, weight);
  if (options.pose_prior) {
    auto learned =
        options.pose_prior->terms(options.learned_prior_weight, options.joint_limit_weight, body);
    for (int j : body) {
      if (j < static_cast<int>(learned.size())) terms[j] = learned[j];
    }
  }
  return terms;
}

// A skinned point of body vertex `vertex` (rest: its position on the shaped rest body).
SkinnedPoint vertexPoint(const BodyModel& model, int vertex, const Eigen::Vector3d& rest,
                         const Eigen::Vector3d& target, double scale = 1.0) {
  SkinnedPoint p;
  p.rest = rest;
  p.weights = model.vertexWeights(vertex);
  p.target = target;
  p.scale = scale;
  if (model.hasPoseCorrectives()) {  // the vertex's rows of posedirs [3, 9 (J - 1)]
    const int J = model.numJoints();
    const std::size_t row = static_cast<std::size_t>(vertex) * 3 * 9 * (J - 1);
    const auto& pd = model.arrays().posedirs;
    p.corrective.assign(pd.begin() + row, pd.begin() + row + 27 * (J - 1));
  }
  return p;
}

// Contact rounds (MarkerFitOptions::contacts) after the marker fit: penetrating vertices of the
// solved pose join the problem as points at their resolved positions; the root and body joints
// are refitted. Updates `solved` and returns the number of contact points added.
Expected<int> resolveContacts(const BodyModel& model, const BodyPose& shaped,
                              const MarkerFitOptions& options, const BodyPose& init,
                              SkinnedPointProblem* problem, SkinnedPointResult* solved) {
  const PenetrationProbe& probe = *options.contacts;
  int added = 0;
  for (int round = 0; round < options.contact_rounds; ++round) {
    BodyPose pose = init;
    pose.translation = solved->translation;
    pose.axis_angles = solved->axis_angles;
    MOJO_ASSIGN_OR_RETURN(auto contacts,
                          probe.contacts(model, pose, options.floor_height, options.contact_margin,
                                         options.contact_points, 8));
    if (contacts.empty()) break;
    std::vector<int> ids;
    for (const auto& c : contacts) ids.push_back(c.vertex);
    MOJO_ASSIGN_OR_RETURN(auto rest, model.evaluateSubset(shaped, ids));
    const double scale = std::sqrt(options.contact_weight);
    for (std::size_t i = 0; i < contacts.size(); ++i)
      problem->points.push_back(
          vertexPoint(model, ids[i], rest.vertices[i], contacts[i].target, scale));
    added += static_cast<int>(contacts.size());
    problem->stage_iterations[0] = 0;
    problem->stage_iterations[1] = options.contact_iterations;
    problem->stage_iterations[2] = 0;
    MOJO_ASSIGN_OR_RETURN(auto again,
                          solveSkinnedPoints(*problem, solved->translation, solved->axis_angles));
    again.iterations += solved->iterations;
    *solved = std::move(again);
  }
  return added;
}

// The analytic path: every marker a skinned point of its vertex.
Expected<MarkerFitResult> fitMarkersAnalytic(const BodyModel& model, const MarkerLayout& layout,
                                             const std::vector<Eigen::Vector3d>& targets,
                                             const BodyPose& init, const MarkerFitOptions& options,
                                             const std::vector<int>& hands) {
  const int J = model.numJoints();
  SkinnedPointProblem problem;
  problem.model = &model;
  problem.rest_joints = model.restJoints(init.betas);
  BodyPose shaped = model.restPose();
  for (std::size_t s = 0; s < init.betas.size() && s < shaped.betas.size(); ++s)
    shaped.betas[s] = init.betas[s];
  MOJO_ASSIGN_OR_RETURN(auto rest_points, model.evaluateSubset(shaped, layout.vertex_ids));
  for (int i = 0; i < layout.size(); ++i)
    problem.points.push_back(
        vertexPoint(model, layout.vertex_ids[i], rest_points.vertices[i], targets[i]));
  problem.stage_of.assign(J, 3);  // joints not fitted (e.g. SMPL-X jaw, eyes) stay fixed
  problem.stage_of[0] = 0;
  for (int j = 1; j <= 21 && j < J; ++j) problem.stage_of[j] = 1;
  for (int h : hands) problem.stage_of[h] = 2;
  problem.priors = priorTerms(model, options, hands);
  for (int s = 0; s < 3; ++s) problem.stage_iterations[s] = options.stage_iterations[s];
  problem.function_tolerance = options.function_tolerance;
  MOJO_ASSIGN_OR_RETURN(auto solved,
                        solveSkinnedPoints(problem, init.translation, init.axis_angles));
  MarkerFitResult result;
  if (options.contacts) {
    MOJO_ASSIGN_OR_RETURN(result.contacts,
                          resolveContacts(model, shaped, options, init, &problem, &solved));
  }
  result.pose = init;
  result.pose.translation = solved.translation;
  result.pose.axis_angles = solved.axis_angles;
  result.iterations = solved.iterations;
  result.converged = solved.converged;
  return result;
}

// Fills marker_errors and rmse of a fitted pose.
Status measureMarkerErrors(const BodyModel& model, const MarkerLayout& layout,
                           const std::vector<Eigen::Vector3d>& targets, MarkerFitResult* result) {
  MOJO_ASSIGN_OR_RETURN(auto fitted, model.evaluateSubset(result->pose, layout.vertex_ids));
  double sum = 0;
  result->marker_errors.clear();
  for (int i = 0; i < layout.size(); ++i) {
    double e = (fitted.vertices[i] - targets[i]).norm();
    result->marker_errors.push_back(e);
    sum += e * e;
  }
  result->rmse = std::sqrt(sum / layout.size());
  return Status::Ok();
}

// The Ceres path's parameter blocks: translation [3], global orientation [3], body joints 1..21
// [63], hand joints [3 H] (at least 3).
struct CeresBlocks {
  std::vector<double> t, global, body, hand;
};

CeresBlocks ceresBlocks(const BodyPose& init, const std::vector<int>& hands) {
  CeresBlocks b;
  b.t.assign(init.translation.data(), init.translation.data() + 3);
  b.global.assign(init.axis_angles.begin(), init.axis_angles.begin() + 3);
  b.body.assign(init.axis_angles.begin() + 3, init.axis_angles.begin() + kBodyJointValues);
  b.hand.assign(std::max<std::size_t>(3, 3 * hands.size()), 0.0);
  for (std::size_t h = 0; h < hands.size(); ++h) {
    for (int k = 0; k < 3; ++k) b.hand[3 * h + k] = init.axis_angles[3 * hands[h] + k];
  }
  return b;
}

// The three stages (root; + body; + hands, skipped without hands or iterations) on one problem;
// adds to result's iterations and sets converged from the last stage run.
Status runCeresStages(const MarkerFitOptions& options, bool has_hands, CeresBlocks* b,
                      ceres::Problem* problem, MarkerFitResult* result) {
  bool last_converged = true;
  for (int stage = 0; stage < 3; ++stage) {
    if (options.stage_iterations[stage] == 0) continue;
    if (stage == 2 && !has_hands) continue;
    stage >= 1 ? problem->SetParameterBlockVariable(b->body.data())
               : problem->SetParameterBlockConstant(b->body.data());
    stage >= 2 ? problem->SetParameterBlockVariable(b->hand.data())
               : problem->SetParameterBlockConstant(b->hand.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = options.stage_iterations[stage];
    so.function_tolerance = options.function_tolerance;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-10;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, problem, &summary);
    if (summary.termination_type == ceres::FAILURE) {
      return Error("fit: the solver failed in stage " + std::to_string(stage + 1) + ": " +
                   summary.message);
    }
    result->iterations += static_cast<int>(summary.iterations.size());
    last_converged = summary.termination_type == ceres::CONVERGENCE;
  }
  result->converged = last_converged;
  return Status::Ok();
}

// The Ceres path (automatic differentiation): the marker residuals and the priors of the body
// and hand blocks.
Expected<MarkerFitResult> fitMarkersCeres(const BodyModel& model, const MarkerLayout& layout,
                                          const std::vector<Eigen::Vector3d>& targets,
                                          const BodyPose& init, const MarkerFitOptions& options,
                                          const std::vector<int>& hands) {
  CeresBlocks b = ceresBlocks(init, hands);
  std::vector<int> ids = layout.vertex_ids;
  MarkerResidual functor{&model, &ids, &targets, &hands, &init};

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  auto* cost =
      new ceres::DynamicAutoDiffCostFunction<MarkerResidual, 8>(new MarkerResidual(functor));
  for (int size : {3, 3, 63, static_cast<int>(b.hand.size())}) cost->AddParameterBlock(size);
  cost->SetNumResiduals(3 * layout.size());
  problem.AddResidualBlock(cost, nullptr,
                           {b.t.data(), b.global.data(), b.body.data(), b.hand.data()});
  const std::vector<JointPriorTerm> terms = priorTerms(model, options, hands);
  problem.AddResidualBlock(
      priorBlockCost(std::vector<JointPriorTerm>(terms.begin() + 1, terms.begin() + kBodyJoints)),
      nullptr, b.body.data());
  if (!hands.empty()) {
    std::vector<JointPriorTerm> hand_terms;
    for (int h : hands) hand_terms.push_back(terms[h]);
    problem.AddResidualBlock(priorBlockCost(hand_terms), nullptr, b.hand.data());
  }
  MarkerFitResult result;
  MOJO_RETURN_IF_ERROR(runCeresStages(options, !hands.empty(), &b, &problem, &result));
  result.pose = init;
  result.pose.translation = Eigen::Vector3d(b.t[0], b.t[1], b.t[2]);
  for (int k = 0; k < 3; ++k) result.pose.axis_angles[k] = b.global[k];
  for (int k = 0; k < 63; ++k) result.pose.axis_angles[3 + k] = b.body[k];
  for (std::size_t h = 0; h < hands.size(); ++h) {
    for (int k = 0; k < 3; ++k) result.pose.axis_angles[3 * hands[h] + k] = b.hand[3 * h + k];
  }
  return result;
}

}  // namespace

Status MarkerFitOptions::validate() const {
  if (!(pose_prior_weight >= 0) || !(hand_prior_weight >= 0))
    return Error("fit options: prior weights must be >= 0");
  if (!(learned_prior_weight >= 0) || !(joint_limit_weight >= 0))
    return Error("fit options: learned_prior_weight and joint_limit_weight must be >= 0");
  if (pose_prior && pose_prior->numJoints() < kBodyJoints)
    return Error("fit options: the pose prior covers " + std::to_string(pose_prior->numJoints()) +
                 " joints, the 22 body joints are needed");
  for (int it : stage_iterations) {
    if (it < 0 || it > 10000) return Error("fit options: stage iterations must be 0 to 10000");
  }
  if (!(function_tolerance > 0)) return Error("fit options: function_tolerance must be positive");
  if (contacts && !analytic_jacobian)
    return Error("fit options: contacts need the analytic Jacobian path");
  return markerFitOptionTable().checkRanges(*this);  // the contact options' ranges
}

std::vector<int> handJoints(const BodyModel& model) {
  std::vector<int> out;
  const int J = model.numJoints();
  if (model.kind() == BodyKind::kBuiltin ||
      (J > kBodyJoints && model.leftHandFirstJoint() < 0 && J <= 30)) {
    for (int j = kBodyJoints; j < J; ++j) out.push_back(j);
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
  if (model.numJoints() < kBodyJoints)
    return Error("fit: the body model needs the 22 SMPL body joints");

  const std::vector<int> hands = handJoints(model);
  MOJO_ASSIGN_OR_RETURN(MarkerFitResult result,
                        options.analytic_jacobian
                            ? fitMarkersAnalytic(model, layout, targets, init, options, hands)
                            : fitMarkersCeres(model, layout, targets, init, options, hands));
  MOJO_RETURN_IF_ERROR(measureMarkerErrors(model, layout, targets, &result));
  return result;
}

std::vector<Expected<MarkerFitResult>> fitMarkersBatch(
    const BodyModel& model, const MarkerLayout& layout,
    const std::vector<std::vector<Eigen::Vector3d>>& targets, const std::vector<BodyPose>& inits,
    const MarkerFitOptions& options, ThreadPool* pool) {
  std::vector<Expected<MarkerFitResult>> out(targets.size(),
                                             Expected<MarkerFitResult>(Error("not fitted")));
  if (inits.size() != targets.size()) {
    for (auto& r : out) r = Error("fit batch: one initial pose per target set expected");
    return out;
  }
  auto one = [&](std::size_t i) {
    try {
      out[i] = fitMarkers(model, layout, targets[i], inits[i], options);
    } catch (const std::exception& e) {  // Ceres or Eigen failures stay in their slot
      out[i] = Error(std::string("fit: ") + e.what());
    }
  };
  if (pool) {
    pool->parallelFor(targets.size(), one);
  } else {
    for (std::size_t i = 0; i < targets.size(); ++i) one(i);
  }
  return out;
}

}  // namespace mojo::engine
