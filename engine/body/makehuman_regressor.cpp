#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "engine/body/makehuman_build.h"

namespace mojo::engine::makehuman {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// The regressor row of one joint: `count` body vertices near it (among those its own or its
// parent's weights reach), weights summing to 1, fitted over the mean and every component.
VectorXd fitRegressorRow(const std::vector<int>& ids, const MatrixXd& mean_pos /*3 x V*/,
                         const std::vector<MatrixXd>& dirs /*S of 3 x V*/,
                         const Eigen::Vector3d& joint_mean, const MatrixXd& joint_dirs /*3 x S*/,
                         double ridge) {
  const int k = static_cast<int>(ids.size()), S = static_cast<int>(dirs.size());
  MatrixXd A(3 * (S + 1), k);
  VectorXd y(3 * (S + 1));
  for (int i = 0; i < k; ++i) {
    A.block<3, 1>(0, i) = mean_pos.col(ids[i]);
    for (int s = 0; s < S; ++s) A.block<3, 1>(3 * (s + 1), i) = dirs[s].col(ids[i]);
  }
  y.head<3>() = joint_mean;
  for (int s = 0; s < S; ++s) y.segment<3>(3 * (s + 1)) = joint_dirs.col(s);
  // KKT system of min |A r - y|^2 + ridge |r - 1/k|^2 subject to sum(r) = 1.
  MatrixXd K = MatrixXd::Zero(k + 1, k + 1);
  K.topLeftCorner(k, k) = 2 * (A.transpose() * A + ridge * MatrixXd::Identity(k, k));
  K.block(0, k, k, 1).setOnes();
  K.block(k, 0, 1, k).setOnes();
  VectorXd rhs(k + 1);
  rhs.head(k) = 2 * (A.transpose() * y + ridge * VectorXd::Constant(k, 1.0 / k));
  rhs[k] = 1;
  return K.fullPivLu().solve(rhs).head(k);
}

// The shape space per vertex: the mean [3, V] and each component [S of 3, V].
struct VertexShapeSpace {
  MatrixXd mean_pos;
  std::vector<MatrixXd> dir_pos;
};

VertexShapeSpace vertexShapeSpace(const ShapeSpace& sp, int V) {
  const int S = static_cast<int>(sp.dirs.cols());
  VertexShapeSpace vs{MatrixXd(3, V), std::vector<MatrixXd>(S, MatrixXd(3, V))};
  for (int v = 0; v < V; ++v) {
    vs.mean_pos.col(v) = sp.mean.segment<3>(3 * v);
    for (int s = 0; s < S; ++s) vs.dir_pos[s].col(v) = sp.dirs.block<3, 1>(3 * v, s);
  }
  return vs;
}

// The body vertices one joint's regressor row may use: those its own or its parent's weights
// reach (>= 0.05), the `count` nearest to the mean joint.
Expected<std::vector<int>> regressorCandidates(const std::vector<double>& weights,
                                               const MatrixXd& mean_pos, const Eigen::Vector3d& jm,
                                               int j, int count) {
  const int V = static_cast<int>(mean_pos.cols());
  const int J = static_cast<int>(smplhJointNames().size());
  const int parent = smplhParents()[j];
  std::vector<std::pair<double, int>> cand;
  for (int v = 0; v < V; ++v) {
    const double* row = weights.data() + static_cast<std::size_t>(v) * J;
    const double reach = row[j] + (parent >= 0 ? row[parent] : 0.0);
    if (reach >= 0.05) cand.emplace_back((mean_pos.col(v) - jm).squaredNorm(), v);
  }
  if (static_cast<int>(cand.size()) < 4)
    return Error("makehuman build: joint '" + smplhJointNames()[j] +
                 "' has fewer than 4 skin vertices near it");
  const int k = std::min<int>(count, static_cast<int>(cand.size()));
  std::partial_sort(cand.begin(), cand.begin() + k, cand.end());
  std::vector<int> ids;
  for (int i = 0; i < k; ++i) ids.push_back(cand[i].second);
  return ids;
}

}  // namespace

// The sparse joint regressor [J, V] row-major from the body vertices, with its error over the
// shape space (beta ~ N(0, I)) in `st`.
Expected<std::vector<double>> jointRegressor(const ShapeSpace& sp,
                                             const std::vector<double>& weights,
                                             const MakeHumanBuildOptions& options, int V, int J,
                                             MakeHumanBuildStats* st) {
  const int S = static_cast<int>(sp.dirs.cols());
  const VertexShapeSpace vs = vertexShapeSpace(sp, V);
  const MatrixXd& mean_pos = vs.mean_pos;
  const std::vector<MatrixXd>& dir_pos = vs.dir_pos;
  std::vector<double> regressor(static_cast<std::size_t>(J) * V, 0.0);
  for (int j = 0; j < J; ++j) {
    const Eigen::Vector3d jm = sp.mean_j.segment<3>(3 * j);
    MOJO_ASSIGN_OR_RETURN(std::vector<int> ids, regressorCandidates(weights, mean_pos, jm, j,
                                                                    options.regressor_vertices));
    const int k = static_cast<int>(ids.size());
    MatrixXd jd(3, S);
    for (int s = 0; s < S; ++s) jd.col(s) = sp.jdirs.block<3, 1>(3 * j, s);
    const VectorXd r = fitRegressorRow(ids, mean_pos, dir_pos, jm, jd, options.regressor_ridge);
    for (int i = 0; i < k; ++i) regressor[static_cast<std::size_t>(j) * V + ids[i]] = r[i];
    // Error over beta ~ N(0, I): |mean error|^2 + sum over components.
    Eigen::Vector3d e0 = -jm;
    double e2 = 0;
    for (int i = 0; i < k; ++i) e0 += r[i] * mean_pos.col(ids[i]);
    e2 += e0.squaredNorm();
    for (int s = 0; s < S; ++s) {
      Eigen::Vector3d e = -jd.col(s);
      for (int i = 0; i < k; ++i) e += r[i] * dir_pos[s].col(ids[i]);
      e2 += e.squaredNorm();
    }
    st->regressor_rms_shape_space += e2 / J;
    st->regressor_max_shape_space = std::max(st->regressor_max_shape_space, std::sqrt(e2));
  }
  st->regressor_rms_shape_space = std::sqrt(st->regressor_rms_shape_space);
  return regressor;
}

// On held-out phenotypes (full targets, not the truncated shape space): the regressor of the
// body vertices against the cube joints, metres.
void measureRegressorOnHeldOut(const std::vector<double>& regressor, const PhenotypeSamples& p,
                               const TargetBasis& b, int N, int C, int V, int J,
                               MakeHumanBuildStats* st) {
  const std::vector<std::string>& names = smplhJointNames();
  const int T = static_cast<int>(p.used.size());
  for (int n = N; n < N + C; ++n) {
    VectorXd w(T);
    for (int t = 0; t < T; ++t) w[t] = p.W(p.used[t], n);
    const VectorXd body = b.base + b.D * w, joints = b.base_j + b.DJ * w;
    for (int j = 0; j < J; ++j) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (int v = 0; v < V; ++v) {
        const double r = regressor[static_cast<std::size_t>(j) * V + v];
        if (r != 0) x += r * body.segment<3>(3 * v);
      }
      const double e = (x - joints.segment<3>(3 * j)).norm();
      st->regressor_mean_phenotypes += e / (C * J);
      if (e > st->regressor_max_phenotypes)
        st->regressor_max_phenotypes = e, st->regressor_worst_joint = names[j];
    }
  }
}

}  // namespace mojo::engine::makehuman
