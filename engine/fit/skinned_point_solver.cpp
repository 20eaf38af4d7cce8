#include "engine/fit/skinned_point_solver.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "engine/body/body_model_eval.h"

namespace mojo::engine {
namespace {

constexpr int kMaxChain = 64;
constexpr int kMaxWeights = 8;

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

// The posed skeleton of one parameter vector, shared by every point: per joint its world
// rotation, its centre, and the derivative map M_k = Rw_parent R_k Jr(theta_k) (a change d of joint
// k's axis-angle turns its subtree by the angle vector M_k d about the centre).
struct Kinematics {
  std::vector<Eigen::Matrix3d> world, turn;
  std::vector<Eigen::Vector3d> centre;
  // With correctives: the pose feature vec(R_j - I) of joints 1.. [9 (J - 1)] (row-major R, as
  // posedirs) and, with derivatives, d feature_j / d theta_j [9 x 3] per joint (index j - 1).
  Eigen::VectorXd feature;
  std::vector<Eigen::Matrix<double, 9, 3>> dfeature;

  void compute(const std::vector<int>& parents, const std::vector<Eigen::Vector3d>& joints,
               const double* x, bool derivatives, bool correctives) {
    const std::size_t J = parents.size();
    world.resize(J), centre.resize(J), turn.resize(J);
    if (correctives) feature.resize(9 * (J - 1)), dfeature.resize(J - 1);
    for (std::size_t j = 0; j < J; ++j) {
      double r[9];
      const double* th = x + 3 + 3 * j;
      axisAngleToMatrix(th, r);
      const Eigen::Matrix3d local =
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r);
      const int p = parents[j];
      if (p < 0) {
        world[j] = local;
        centre[j] = joints[j];
      } else {
        world[j] = world[p] * local;
        centre[j] = centre[p] + world[p] * (joints[j] - joints[p]);
      }
      Eigen::Matrix3d jr;
      if (derivatives) {
        jr = rightJacobian(Eigen::Vector3d(th[0], th[1], th[2]));
        turn[j] = (p < 0 ? Eigen::Matrix3d::Identity() : world[p]) * local * jr;
      }
      if (correctives && j > 0) {
        for (int k = 0; k < 9; ++k) feature[9 * (j - 1) + k] = r[k] - (k % 4 == 0 ? 1.0 : 0.0);
        if (derivatives) {
          // R(theta + d) ~= R exp([Jr d]x): dR / dd_c = R [Jr e_c]x.
          for (int c = 0; c < 3; ++c) {
            const Eigen::Matrix3d d = local * skew(jr.col(c));
            for (int k = 0; k < 9; ++k) dfeature[j - 1](k, c) = d(k / 3, k % 3);
          }
        }
      }
    }
  }
};

// One point's residual (3) and its Jacobian blocks: the translation (identity), then the
// axis-angle of every joint on the point's kinematic chain (the ancestors of its skinning
// joints). Joint k's change turns the point by w = M_k d about c_k, so the point moves by
// sum_j w_ij (w x (y_ij - c_k)) over its skinning joints j below k.
class PointCost {
 public:
  PointCost(const std::vector<int>& parents, const std::vector<Eigen::Vector3d>& rest_joints,
            const SkinnedPoint& p)
      : target_(p.target), scale_(p.scale) {
    std::vector<bool> on_chain(parents.size(), false);
    for (const auto& [j, w] : p.weights) {
      for (int a = j; a >= 0; a = parents[a]) on_chain[a] = true;
    }
    // Joints whose correctives move the point join its columns (all of them, so the normal
    // matrix is exact: leaving their cross terms out slowed the convergence fourfold).
    std::vector<bool> moves = on_chain;
    const int P = static_cast<int>(p.corrective.size() / 3);
    if (P > 0) {
      corrective_ = Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>>(
          p.corrective.data(), 3, P);
      for (int j = 1; j <= P / 9; ++j) {
        if (corrective_.middleCols(9 * (j - 1), 9).cwiseAbs().maxCoeff() != 0) moves[j] = true;
      }
    }
    for (std::size_t j = 0; j < parents.size(); ++j) {
      if (moves[j]) chain_.push_back(static_cast<int>(j));  // parents before children
    }
    MOJO_CHECK(chain_.size() <= kMaxChain && p.weights.size() <= kMaxWeights);
    for (const auto& [j, w] : p.weights) {
      Weight q;
      q.joint = j;
      q.weight = w;
      q.offset = p.rest - rest_joints[j];
      // Chain slots of j's ancestors (j included): bit c set when chain_[c] is above j.
      for (std::size_t c = 0; c < chain_.size(); ++c) {
        for (int a = j; a >= 0; a = parents[a]) {
          if (a == chain_[c]) q.above |= (1ull << c);
        }
      }
      weights_.push_back(q);
    }
  }
  const std::vector<int>& chain() const { return chain_; }
  bool hasCorrectives() const { return corrective_.cols() > 0; }

  // jac: 1 + chain blocks of 3x3 row-major (the chain: the skinning joints' ancestors and the
  // joints whose correctives move the point).
  // index: the full parameter -> active column map; blocks of inactive joints are not computed.
  void evaluate(const Kinematics& k, const double* x, double* residual, double (*jac)[9],
                const std::vector<int>* index) const {
    Eigen::Vector3d y[kMaxWeights];
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    const Eigen::Vector3d corr =
        hasCorrectives() ? Eigen::Vector3d(corrective_ * k.feature) : Eigen::Vector3d::Zero();
    for (std::size_t q = 0; q < weights_.size(); ++q) {
      const int j = weights_[q].joint;
      y[q] = k.world[j] * (weights_[q].offset + corr) + k.centre[j];
      v += weights_[q].weight * y[q];
    }
    const Eigen::Vector3d r = scale_ * (v + Eigen::Vector3d(x[0], x[1], x[2]) - target_);
    for (int i = 0; i < 3; ++i) residual[i] = r[i];
    if (!jac) return;
    for (int i = 0; i < 9; ++i) jac[0][i] = (i % 4 == 0) ? scale_ : 0.0;
    for (std::size_t c = 0; c < chain_.size(); ++c) {
      const int j = chain_[c];
      if ((*index)[3 + 3 * j] < 0) continue;
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      for (std::size_t q = 0; q < weights_.size(); ++q) {
        if (weights_[q].above & (1ull << c)) d += weights_[q].weight * (y[q] - k.centre[j]);
      }
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> out(jac[1 + c]);
      out = -scale_ * skew(d) * k.turn[j];
    }
    if (!hasCorrectives()) return;
    // The corrective offset moves the point by A corr, A = sum_q w_q Rw_q; joint j's change
    // moves it by A C_j dfeature_j d (C_j: the corrective's 9 columns of joint j).
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    for (const Weight& q : weights_) a += q.weight * k.world[q.joint];
    const Eigen::Matrix3d sa = scale_ * a;
    for (std::size_t c = 0; c < chain_.size(); ++c) {
      const int j = chain_[c];
      if (j == 0 || (*index)[3 + 3 * j] < 0) continue;  // the root's rotation has no corrective
      const Eigen::Matrix3d cd = corrective_.middleCols<9>(9 * (j - 1)) * k.dfeature[j - 1];
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(jac[1 + c]) += sa * cd;
    }
  }

 private:
  struct Weight {
    int joint = 0;
    double weight = 0;
    Eigen::Vector3d offset;        // rest point - rest joint
    unsigned long long above = 0;  // chain slots of the joint and its ancestors
  };
  Eigen::Vector3d target_;
  double scale_;
  std::vector<int> chain_;
  std::vector<Weight> weights_;
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> corrective_;  // [3, 9 (J - 1)]
};

// The minimum of one joint's prior alone (a convex piecewise quadratic: the Gaussian term plus
// the limit penalty), by Newton steps on the active limits from theta; returns its cost there.
// With no precision and no violated limit every theta is a minimum and theta is kept.
double decoupledPriorMinimum(const JointPriorTerm& t, Eigen::Vector3d* theta) {
  auto costAt = [&](const Eigen::Vector3d& th, Eigen::Vector3d* g, Eigen::Matrix3d* h) {
    const Eigen::Vector3d e = th - t.mean;
    double c = e.dot(t.precision * e);
    if (g) *g = t.precision * e, *h = t.precision;
    for (int k = 0; k < 3 && t.limit_weight > 0; ++k) {
      const double over = th[k] > t.upper[k]   ? th[k] - t.upper[k]
                          : th[k] < t.lower[k] ? th[k] - t.lower[k]
                                               : 0.0;
      if (over == 0) continue;
      c += t.limit_weight * over * over;
      if (g) (*g)[k] += t.limit_weight * over, (*h)(k, k) += t.limit_weight;
    }
    return c;
  };
  Eigen::Vector3d g;
  Eigen::Matrix3d h;
  double c = costAt(*theta, &g, &h);
  for (int it = 0; it < 20 && g.squaredNorm() > 1e-30; ++it) {
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(h);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 1e-300).all()) break;
    const Eigen::Vector3d next = *theta - ldlt.solve(g);
    const double cn = costAt(next, nullptr, nullptr);
    if (!(cn < c)) break;
    *theta = next;
    c = costAt(*theta, &g, &h);
  }
  return c;
}

Status checkProblem(const SkinnedPointProblem& problem, const std::vector<double>& axis_angles) {
  if (!problem.model) return Error("skinned point fit: no body model");
  const int J = problem.model->numJoints();
  if (static_cast<int>(problem.rest_joints.size()) != J ||
      static_cast<int>(problem.stage_of.size()) != J ||
      static_cast<int>(problem.priors.size()) != J || static_cast<int>(axis_angles.size()) != 3 * J)
    return Error("skinned point fit: rest joints, stages, priors and pose must cover all " +
                 std::to_string(J) + " joints");
  if (problem.points.empty()) return Error("skinned point fit: no points");
  for (const auto& p : problem.points) {
    if (!p.target.allFinite() || !p.rest.allFinite() || !std::isfinite(p.scale))
      return Error("skinned point fit: a point or target is not finite");
    if (p.weights.empty() || p.weights.size() > kMaxWeights)
      return Error("skinned point fit: every point needs 1 to 8 skinning weights");
    for (const auto& [j, w] : p.weights) {
      if (j < 0 || j >= J) return Error("skinned point fit: a skinning weight names no joint");
    }
    if (!p.corrective.empty() && J > kMaxChain)
      return Error("skinned point fit: pose correctives are supported up to " +
                   std::to_string(kMaxChain) + " joints (the model has " + std::to_string(J) + ")");
    if (!p.corrective.empty() && p.corrective.size() != static_cast<std::size_t>(27 * (J - 1)))
      return Error("skinned point fit: a point's correctives must be [3, 9 (J - 1)] = " +
                   std::to_string(27 * (J - 1)) + " values");
  }
  return Status::Ok();
}

// The objective: sum over points of |residual|^2 plus every joint's prior (joint 0's ignored),
// with, on request, the normal equations J^T J (lower triangle) and J^T r over the active
// columns (index: full parameter -> active column, -1 inactive).
class Objective {
 public:
  explicit Objective(const SkinnedPointProblem& problem)
      : problem_(problem), parents_(problem.model->arrays().parents) {
    costs_.reserve(problem.points.size());
    for (const auto& p : problem.points) costs_.emplace_back(parents_, problem.rest_joints, p);
    for (const PointCost& pc : costs_) correctives_ = correctives_ || pc.hasCorrectives();
  }

  const std::vector<PointCost>& costs() const { return costs_; }

  // v: [3 + 3 J] translation then axis-angles. jtj, jtr: null for the cost alone.
  double operator()(const Eigen::VectorXd& v, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr,
                    const std::vector<int>* index) {
    double c = 0;
    kin_.compute(parents_, problem_.rest_joints, v.data(), jtj != nullptr, correctives_);
    for (const PointCost& pc : costs_) {
      double r[3];
      pc.evaluate(kin_, v.data(), r, jtj ? jac_ : nullptr, index);
      c += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
      if (jtj) accumulatePoint(pc.chain(), r, *index, jtj, jtr);
    }
    addPriors(v, jtj, jtr, index, &c);
    return c;
  }

 private:
  // One point's blocks of the normal equations, from jac_.
  void accumulatePoint(const std::vector<int>& chain, const double* r,
                       const std::vector<int>& index, Eigen::MatrixXd* jtj,
                       Eigen::VectorXd* jtr) const {
    // Active columns of this point: translation (always active) and its chain joints.
    int cols[1 + kMaxChain], count = 0;
    const double* jb[1 + kMaxChain];
    cols[count] = 0, jb[count++] = jac_[0];
    for (std::size_t q = 0; q < chain.size(); ++q) {
      const int idx = index[3 + 3 * chain[q]];
      if (idx >= 0) cols[count] = idx, jb[count++] = jac_[1 + q];
    }
    // Only the lower triangle of J^T J is accumulated (the Cholesky reads no other); the
    // columns ascend along the chain (parents first), so block (b, a) with b > a is below.
    const Eigen::Vector3d rv(r[0], r[1], r[2]);
    for (int a = 0; a < count; ++a) {
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> ja(jb[a]);
      jtr->segment<3>(cols[a]) += ja.transpose() * rv;
      for (int b = a; b < count; ++b) {
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jbm(jb[b]);
        jtj->block<3, 3>(cols[b], cols[a]).noalias() += jbm.transpose() * ja;
      }
    }
  }

  // The joints' priors (Gaussian and limits) added to *c and, with jtj, to the normal equations.
  void addPriors(const Eigen::VectorXd& v, Eigen::MatrixXd* jtj, Eigen::VectorXd* jtr,
                 const std::vector<int>* index, double* c) const {
    const int J = problem_.model->numJoints();
    for (int j = 1; j < J; ++j) {
      const JointPriorTerm& t = problem_.priors[j];
      const Eigen::Vector3d th = v.segment<3>(3 + 3 * j);
      const Eigen::Vector3d e = th - t.mean;
      const Eigen::Vector3d ae = t.precision * e;
      *c += e.dot(ae);
      Eigen::Vector3d g = ae;
      Eigen::Vector3d h = Eigen::Vector3d::Zero();
      if (t.limit_weight > 0) {
        for (int k = 0; k < 3; ++k) {
          const double over = th[k] > t.upper[k]   ? th[k] - t.upper[k]
                              : th[k] < t.lower[k] ? th[k] - t.lower[k]
                                                   : 0.0;
          if (over != 0) {
            *c += t.limit_weight * over * over;
            g[k] += t.limit_weight * over;
            h[k] = t.limit_weight;
          }
        }
      }
      // The cone limit: w (|theta| - L)^2 beyond L; half gradient w (|theta| - L) u, Hessian
      // w (u u^T + (|theta| - L) / |theta| (I - u u^T)) with u = theta / |theta|.
      Eigen::Matrix3d cone = Eigen::Matrix3d::Zero();
      const double angle = th.norm();
      if (t.angle_limit_weight > 0 && angle > t.angle_limit && angle > 0) {
        const double over = angle - t.angle_limit;
        const Eigen::Vector3d u = th / angle;
        *c += t.angle_limit_weight * over * over;
        g += t.angle_limit_weight * over * u;
        cone =
            t.angle_limit_weight *
            (u * u.transpose() + over / angle * (Eigen::Matrix3d::Identity() - u * u.transpose()));
      }
      if (jtj && (*index)[3 + 3 * j] >= 0) {
        const int idx = (*index)[3 + 3 * j];
        jtr->segment<3>(idx) += g;
        jtj->block<3, 3>(idx, idx) += t.precision + cone;
        jtj->block<3, 3>(idx, idx).diagonal() += h;
      }
    }
  }

  const SkinnedPointProblem& problem_;
  const std::vector<int>& parents_;
  std::vector<PointCost> costs_;
  bool correctives_ = false;
  Kinematics kin_;
  double jac_[1 + kMaxChain][9];
};

// The active parameters of one stage: the translation and every joint fitted by this stage or an
// earlier one that some point depends on.
struct StageColumns {
  std::vector<int> index;  // [3 + 3 J] full parameter -> active column, -1 inactive
  int n = 0;               // active columns
  int new_joints = 0;      // joints whose first stage this is
};

StageColumns stageColumns(const SkinnedPointProblem& problem, const std::vector<bool>& touched,
                          int stage) {
  const int J = static_cast<int>(touched.size());
  StageColumns s;
  s.index.assign(3 + 3 * J, -1);
  for (int k = 0; k < 3; ++k) s.index[k] = s.n++;
  for (int j = 0; j < J; ++j) {
    if (problem.stage_of[j] <= stage && touched[j]) {
      for (int k = 0; k < 3; ++k) s.index[3 + 3 * j + k] = s.n++;
      if (problem.stage_of[j] == stage) ++s.new_joints;
    }
  }
  return s;
}

// The Levenberg-Marquardt step: (J^T J + lambda diag) step = -J^T r, with damped as workspace.
inline void dampedStep(const Eigen::MatrixXd& jtj, const Eigen::VectorXd& jtr, double lambda,
                       Eigen::MatrixXd* damped, Eigen::VectorXd* step) {
  const int n = static_cast<int>(jtj.rows());
  *damped = jtj;
  for (int d = 0; d < n; ++d) (*damped)(d, d) += lambda * std::max(jtj(d, d), 1e-9);
  // The damped normal matrix is symmetric positive definite (J^T J + priors + lambda diag):
  // Cholesky (a pivoting LDL^T only if rounding made it indefinite).
  // Eigen's unblocked factorisation: at n <= ~100 the blocked one spends most of its time
  // packing blocks for matrix products.
  if (Eigen::internal::llt_inplace<double, Eigen::Lower>::unblocked(*damped) == -1) {
    *step = -jtr;
    damped->triangularView<Eigen::Lower>().solveInPlace(*step);
    damped->triangularView<Eigen::Lower>().transpose().solveInPlace(*step);
  } else {
    *damped = jtj;  // not positive definite to rounding: a pivoting LDL^T
    for (int d = 0; d < n; ++d) (*damped)(d, d) += lambda * std::max(jtj(d, d), 1e-9);
    *step = damped->ldlt().solve(-jtr);
  }
}

// Where the solve stands: the parameters [3 + 3 J], their objective, iterations so far.
struct SolveState {
  Eigen::VectorXd x;
  double current = 0;
  int iterations = 0;
  bool converged = true;
};

// One stage's Levenberg-Marquardt iterations over its active columns: a step is accepted when
// it lowers the cost (lambda / 3), else lambda * 4; converged on a small relative decrease or
// step, or when lambda exceeds 1e8.
void runStage(const SkinnedPointProblem& problem, const StageColumns& cols, int max_iterations,
              Objective* cost, SolveState* s) {
  const int n = cols.n, N = static_cast<int>(cols.index.size());
  Eigen::MatrixXd jtj(n, n), damped(n, n);
  Eigen::VectorXd jtr(n), step(n), candidate(N);
  double lambda = 1e-4;
  jtj.setZero();
  jtr.setZero();
  s->current = (*cost)(s->x, &jtj, &jtr, &cols.index);
  s->converged = false;
  for (int it = 0; it < max_iterations; ++it) {
    ++s->iterations;
    dampedStep(jtj, jtr, lambda, &damped, &step);
    candidate = s->x;
    for (int k = 0; k < N; ++k) {
      if (cols.index[k] >= 0) candidate[k] += step[cols.index[k]];
    }
    const double trial = (*cost)(candidate, nullptr, nullptr, &cols.index);
    if (trial < s->current) {
      const double decrease = (s->current - trial) / std::max(s->current, 1e-30);
      s->x = candidate;
      s->current = trial;
      lambda = std::max(lambda / 3, 1e-9);
      if (decrease < problem.function_tolerance || step.norm() < 1e-10) {
        s->converged = true;
        break;
      }
      jtj.setZero();
      jtr.setZero();
      s->current = (*cost)(s->x, &jtj, &jtr, &cols.index);
    } else {
      lambda *= 4;
      if (lambda > 1e8) {
        s->converged = true;  // no further decrease possible: a minimum to working precision
        break;
      }
    }
  }
}

// Joints no point depends on (e.g. fingers without markers) are decoupled: only their prior
// sees them, so each is solved on its own (decoupledPriorMinimum) instead of widening every
// normal matrix of the LM by three columns.
void solveDecoupledJoints(const SkinnedPointProblem& problem, const std::vector<bool>& touched,
                          SolveState* s) {
  const int J = static_cast<int>(touched.size());
  for (int j = 1; j < J; ++j) {
    const int stage = problem.stage_of[j];
    if (touched[j] || stage > 2 || problem.stage_iterations[stage] == 0) continue;
    Eigen::Vector3d th = s->x.segment<3>(3 + 3 * j);
    s->current += decoupledPriorMinimum(problem.priors[j], &th);
    s->x.segment<3>(3 + 3 * j) = th;
  }
}

}  // namespace

Expected<SkinnedPointResult> solveSkinnedPoints(const SkinnedPointProblem& problem,
                                                const Eigen::Vector3d& translation,
                                                const std::vector<double>& axis_angles) {
  MOJO_RETURN_IF_ERROR(checkProblem(problem, axis_angles));
  const int J = problem.model->numJoints();
  const int N = 3 + 3 * J;
  Objective cost(problem);
  SolveState s;
  s.x.resize(N);
  s.x.head<3>() = translation;
  for (int k = 0; k < 3 * J; ++k) s.x[3 + k] = axis_angles[k];

  std::vector<bool> touched(J, false);  // joints some point depends on
  for (const PointCost& pc : cost.costs()) {
    for (int j : pc.chain()) touched[j] = true;
  }
  for (int stage = 0; stage < 3; ++stage) {
    const int max_iterations = problem.stage_iterations[stage];
    const StageColumns cols = stageColumns(problem, touched, stage);
    if (max_iterations == 0 || (stage > 0 && cols.new_joints == 0)) continue;
    runStage(problem, cols, max_iterations, &cost, &s);
  }
  solveDecoupledJoints(problem, touched, &s);
  if (!s.x.allFinite()) return Error("skinned point fit: the solution is not finite");
  SkinnedPointResult result;
  result.iterations = s.iterations;
  result.converged = s.converged;
  result.cost = s.current;
  result.translation = s.x.head<3>();
  result.axis_angles.assign(s.x.data() + 3, s.x.data() + N);
  return result;
}

}  // namespace mojo::engine
