#include "engine/fit/marker_fit.h"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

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

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Right Jacobian of SO(3): R(theta + d) ~= R(theta) exp([Jr(theta) d]x).
Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& theta) {
  const double a = theta.norm();
  const Eigen::Matrix3d k = skew(theta);
  if (a < 1e-8) return Eigen::Matrix3d::Identity() - 0.5 * k;
  return Eigen::Matrix3d::Identity() - (1 - std::cos(a)) / (a * a) * k +
         (a - std::sin(a)) / (a * a * a) * k * k;
}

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

// One marker's residual (3: fitted minus target, metres) with analytic derivatives, for models
// without pose correctives (the built-in body; SMPL-family models use MarkerResidual). Parameter
// blocks: the translation, then the axis-angle of every joint on the marker's kinematic chain
// (the ancestors of its skinning joints), so Ceres sees the Jacobian's sparsity. A change d of
// joint k's axis-angle turns its subtree by w = Rw_parent R_k Jr(theta_k) d about the joint centre
// c_k, so the marker moves by sum_j w_ij (w x (y_ij - c_k)) over its joints j below k.
class AnalyticMarkerCost : public ceres::CostFunction {
 public:
  AnalyticMarkerCost(const BodyModel& model, const std::vector<Eigen::Vector3d>& rest_joints,
                     const Eigen::Vector3d& rest_point, int vertex, const Eigen::Vector3d& target)
      : parents_(model.arrays().parents),
        joints_(rest_joints),
        point_(rest_point),
        target_(target) {
    std::vector<bool> on_chain(model.numJoints(), false);
    for (const auto& [j, w] : model.vertexWeights(vertex)) {
      for (int a = j; a >= 0; a = parents_[a]) on_chain[a] = true;
    }
    for (int j = 0; j < model.numJoints(); ++j) {
      if (on_chain[j]) chain_.push_back(j);  // parents before children
    }
    slot_.assign(model.numJoints(), -1);
    for (std::size_t c = 0; c < chain_.size(); ++c) slot_[chain_[c]] = static_cast<int>(c);
    for (const auto& [j, w] : model.vertexWeights(vertex)) weights_.emplace_back(slot_[j], w);
    set_num_residuals(3);
    mutable_parameter_block_sizes()->push_back(3);
    for (std::size_t c = 0; c < chain_.size(); ++c) mutable_parameter_block_sizes()->push_back(3);
  }
  const std::vector<int>& chain() const { return chain_; }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(chain_.size());
    Eigen::Matrix3d local[64], world[64];
    Eigen::Vector3d centre[64];
    MOJO_CHECK(n <= 64);
    for (int c = 0; c < n; ++c) {
      const int j = chain_[c];
      double r[9];
      axisAngleToMatrix(params[1 + c], r);
      local[c] = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r);
      const int p = parents_[j] < 0 ? -1 : slot_[parents_[j]];
      if (p < 0) {
        world[c] = local[c];
        centre[c] = joints_[j];
      } else {
        world[c] = world[p] * local[c];
        centre[c] = centre[p] + world[p] * (joints_[j] - joints_[parents_[j]]);
      }
    }
    Eigen::Vector3d y[8];
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    MOJO_CHECK(weights_.size() <= 8);
    for (std::size_t q = 0; q < weights_.size(); ++q) {
      const int c = weights_[q].first;
      y[q] = world[c] * (point_ - joints_[chain_[c]]) + centre[c];
      v += weights_[q].second * y[q];
    }
    const Eigen::Vector3d r =
        v + Eigen::Vector3d(params[0][0], params[0][1], params[0][2]) - target_;
    for (int k = 0; k < 3; ++k) residuals[k] = r[k];
    if (!jacobians) return true;
    if (jacobians[0]) {
      for (int k = 0; k < 9; ++k) jacobians[0][k] = (k % 4 == 0) ? 1.0 : 0.0;
    }
    for (int c = 0; c < n; ++c) {
      if (!jacobians[1 + c]) continue;
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      for (std::size_t q = 0; q < weights_.size(); ++q) {
        // Joint weights_[q] lies below chain joint c when c is on its ancestor path.
        for (int a = weights_[q].first; a >= 0;
             a = parents_[chain_[a]] < 0 ? -1 : slot_[parents_[chain_[a]]]) {
          if (a == c) {
            d += weights_[q].second * (y[q] - centre[c]);
            break;
          }
        }
      }
      const int j = chain_[c];
      const int p = parents_[j] < 0 ? -1 : slot_[parents_[j]];
      const Eigen::Matrix3d m =
          (p < 0 ? Eigen::Matrix3d::Identity() : world[p]) * local[c] *
          rightJacobian(Eigen::Vector3d(params[1 + c][0], params[1 + c][1], params[1 + c][2]));
      const Eigen::Matrix3d block = -skew(d) * m;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(jacobians[1 + c]);
      out = block;
    }
    return true;
  }

 private:
  const std::vector<int>& parents_;
  const std::vector<Eigen::Vector3d>& joints_;
  Eigen::Vector3d point_, target_;
  std::vector<int> chain_, slot_;
  std::vector<std::pair<int, double>> weights_;  // (chain slot, weight)
};

// Fits with the analytic per-marker residuals and a small Levenberg-Marquardt of its own: the
// normal equations are accumulated block by block (each marker touches only its chain), solved
// densely over the active parameters (3 + 3 x joints of the stage), with no allocation per
// iteration. Ceres' general machinery costs ~0.4 ms of set-up per frame here; this loop does not.
Expected<MarkerFitResult> fitMarkersSparse(const BodyModel& model, const MarkerLayout& layout,
                                           const std::vector<Eigen::Vector3d>& targets,
                                           const BodyPose& init, const MarkerFitOptions& options,
                                           const std::vector<int>& hands) {
  const int J = model.numJoints();
  const int M = layout.size();
  BodyPose pose = init;
  const std::vector<Eigen::Vector3d> rest_joints = model.restJoints(init.betas);
  BodyPose shaped = model.restPose();
  for (std::size_t s = 0; s < init.betas.size() && s < shaped.betas.size(); ++s)
    shaped.betas[s] = init.betas[s];
  MOJO_ASSIGN_OR_RETURN(auto rest_points, model.evaluateSubset(shaped, layout.vertex_ids));
  std::vector<std::unique_ptr<AnalyticMarkerCost>> costs;
  for (int i = 0; i < M; ++i) {
    costs.push_back(std::make_unique<AnalyticMarkerCost>(
        model, rest_joints, rest_points.vertices[i], layout.vertex_ids[i], targets[i]));
  }
  std::vector<int> stage_of(J, 3);  // joints not fitted (e.g. SMPL-X jaw, eyes) stay fixed
  stage_of[0] = 0;
  for (int j = 1; j <= 21 && j < J; ++j) stage_of[j] = 1;
  for (int h : hands) stage_of[h] = 2;
  std::vector<double> prior_weight(J, 0.0);
  for (int j = 1; j < J; ++j) {
    if (stage_of[j] == 1) prior_weight[j] = options.pose_prior_weight;
    if (stage_of[j] == 2) prior_weight[j] = options.hand_prior_weight;
  }

  // Parameters: x[0..2] translation, x[3 + 3 j ..] joint j's axis-angle.
  const int N = 3 + 3 * J;
  Eigen::VectorXd x(N);
  x.head<3>() = pose.translation;
  for (int k = 0; k < 3 * J; ++k) x[3 + k] = pose.axis_angles[k];
  std::vector<const double*> blocks(64);
  double jac_storage[65][9];
  double* jac[65];
  for (int b = 0; b < 65; ++b) jac[b] = jac_storage[b];

  auto cost = [&](const Eigen::VectorXd& v, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr,
                  const std::vector<int>* index) {
    double c = 0;
    for (int i = 0; i < M; ++i) {
      const auto& chain = costs[i]->chain();
      blocks[0] = v.data();
      for (std::size_t q = 0; q < chain.size(); ++q) blocks[1 + q] = v.data() + 3 + 3 * chain[q];
      double r[3];
      costs[i]->Evaluate(blocks.data(), r, jtj ? jac : nullptr);
      c += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      if (!jtj) continue;
      // Active columns of this marker: translation (always active) and its chain joints.
      int cols[1 + 64], count = 0;
      const double* jb[1 + 64];
      cols[count] = 0, jb[count++] = jac[0];
      for (std::size_t q = 0; q < chain.size(); ++q) {
        int idx = (*index)[3 + 3 * chain[q]];
        if (idx >= 0) cols[count] = idx, jb[count++] = jac[1 + q];
      }
      for (int a = 0; a < count; ++a) {
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> ja(jb[a]);
        jtr->segment<3>(cols[a]) += ja.transpose() * Eigen::Vector3d(r[0], r[1], r[2]);
        for (int b = a; b < count; ++b) {
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jbm(jb[b]);
          Eigen::Matrix3d blk = ja.transpose() * jbm;
          jtj->block<3, 3>(cols[a], cols[b]) += blk;
          if (b != a) jtj->block<3, 3>(cols[b], cols[a]) += blk.transpose();
        }
      }
    }
    for (int j = 1; j < J; ++j) {
      if (prior_weight[j] <= 0) continue;
      const Eigen::Vector3d th = v.segment<3>(3 + 3 * j);
      c += prior_weight[j] * th.squaredNorm();
      if (jtj && (*index)[3 + 3 * j] >= 0) {
        const int idx = (*index)[3 + 3 * j];
        jtr->segment<3>(idx) += prior_weight[j] * th;
        jtj->block<3, 3>(idx, idx) += prior_weight[j] * Eigen::Matrix3d::Identity();
      }
    }
    return c;
  };

  MarkerFitResult result;
  bool converged = true;
  for (int stage = 0; stage < 3; ++stage) {
    const int max_iterations = options.stage_iterations[stage];
    if (max_iterations == 0) continue;
    if (stage == 2 && hands.empty()) continue;
    // Map full parameter index -> active index (translation, then the stage's joints).
    std::vector<int> index(N, -1);
    int n = 0;
    for (int k = 0; k < 3; ++k) index[k] = n++;
    for (int j = 0; j < J; ++j) {
      if (stage_of[j] <= stage) {
        for (int k = 0; k < 3; ++k) index[3 + 3 * j + k] = n++;
      }
    }
    Eigen::MatrixXd jtj(n, n);
    Eigen::VectorXd jtr(n), step(n), candidate(N);
    double lambda = 1e-4;
    jtj.setZero();
    jtr.setZero();
    double current = cost(x, &jtj, &jtr, &index);
    converged = false;
    for (int it = 0; it < max_iterations; ++it) {
      ++result.iterations;
      Eigen::MatrixXd damped = jtj;
      for (int d = 0; d < n; ++d) damped(d, d) += lambda * std::max(jtj(d, d), 1e-9);
      step = damped.ldlt().solve(-jtr);
      candidate = x;
      for (int k = 0; k < N; ++k) {
        if (index[k] >= 0) candidate[k] += step[index[k]];
      }
      const double trial = cost(candidate, nullptr, nullptr, &index);
      if (trial < current) {
        const double decrease = (current - trial) / std::max(current, 1e-30);
        x = candidate;
        current = trial;
        lambda = std::max(lambda / 3, 1e-9);
        if (decrease < options.function_tolerance || step.norm() < 1e-10) {
          converged = true;
          break;
        }
        jtj.setZero();
        jtr.setZero();
        current = cost(x, &jtj, &jtr, &index);
      } else {
        lambda *= 4;
        if (lambda > 1e8) {
          converged = true;  // no further decrease possible: a minimum to working precision
          break;
        }
      }
    }
  }
  result.converged = converged;
  result.pose = pose;
  result.pose.translation = x.head<3>();
  for (int k = 0; k < 3 * J; ++k) result.pose.axis_angles[k] = x[3 + k];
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
  if (options.analytic_jacobian && !model.hasPoseCorrectives()) {
    MOJO_ASSIGN_OR_RETURN(MarkerFitResult fast,
                          fitMarkersSparse(model, layout, targets, init, options, hands));
    MOJO_RETURN_IF_ERROR(measureMarkerErrors(model, layout, targets, &fast));
    return fast;
  }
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
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = options.stage_iterations[stage];
    so.function_tolerance = options.function_tolerance;
    so.gradient_tolerance = 1e-14;
    so.parameter_tolerance = 1e-10;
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
  MOJO_RETURN_IF_ERROR(measureMarkerErrors(model, layout, targets, &result));
  return result;
}

}  // namespace mojo::engine
