#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "engine/body/makehuman_build.h"

namespace mojo::engine::makehuman {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

Eigen::Vector3d evalPoint(const LinearPoint& p, const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (const auto& [i, c] : p) x += c * v[i];
  return x;
}

}  // namespace

Expected<PhenotypeSamples> samplePhenotypes(const Inputs& in,
                                            const MakeHumanBuildOptions& options) {
  std::mt19937_64 rng(options.seed);
  const int T_all = static_cast<int>(in.targets.size());
  const int N = options.samples, C = options.check_samples;
  PhenotypeSamples p;
  p.W.resize(T_all, N + C);
  for (int n = 0; n < N + C; ++n) {
    const auto factors = makeHumanFactors(sampleAdult(options.population, &rng));
    for (int t = 0; t < T_all; ++t) {
      MOJO_ASSIGN_OR_RETURN(double w, makeHumanTargetWeight(in.targets[t].name, factors));
      p.W(t, n) = w;
    }
  }
  for (int t = 0; t < T_all; ++t) {
    if (p.W.row(t).cwiseAbs().maxCoeff() > 0 && !in.targets[t].offsets.empty()) p.used.push_back(t);
  }
  if (p.used.empty())
    return Error("makehuman build: no target has a weight for the sampled adults");
  return p;
}

TargetBasis targetBasis(const Inputs& in, const std::vector<LinearPoint>& joint_points,
                        const std::vector<int>& used, int V) {
  const int J = static_cast<int>(joint_points.size()), T = static_cast<int>(used.size());
  TargetBasis b;
  b.D = MatrixXd::Zero(3 * V, T);
  b.DJ = MatrixXd::Zero(3 * J, T);
  {
    std::vector<std::vector<std::pair<int, double>>> feeds(in.mesh.vertices.size());
    for (int j = 0; j < J; ++j) {
      for (const auto& [v, c] : joint_points[j]) feeds[v].emplace_back(j, c);
    }
    for (int t = 0; t < T; ++t) {
      for (const auto& [v, d] : in.targets[used[t]].offsets) {
        const Eigen::Vector3d dm = d * kDecimetre;
        if (v < V) b.D.block<3, 1>(3 * v, t) = dm;
        for (const auto& [j, c] : feeds[v]) b.DJ.block<3, 1>(3 * j, t) += c * dm;
      }
    }
  }
  b.base.resize(3 * V);
  b.base_j.resize(3 * J);
  std::vector<Eigen::Vector3d> full = in.mesh.vertices;
  for (auto& x : full) x *= kDecimetre;
  for (int v = 0; v < V; ++v) b.base.segment<3>(3 * v) = full[v];
  for (int j = 0; j < J; ++j) b.base_j.segment<3>(3 * j) = evalPoint(joint_points[j], full);
  return b;
}

// PCA in target-weight space: shapes = base + D w, Cov = D C_w D^T. With C_w = R R^T
// (R symmetric square root), the eigenvectors of R G R (G = D^T D) give the components D R u.
Expected<ShapeSpace> shapeSpacePca(const PhenotypeSamples& p, const TargetBasis& b, int N, int S) {
  const int T = static_cast<int>(p.used.size());
  ShapeSpace sp;
  sp.Wu.resize(T, N);
  for (int t = 0; t < T; ++t) sp.Wu.row(t) = p.W.row(p.used[t]).head(N);
  const VectorXd w_mean = sp.Wu.rowwise().mean();
  const MatrixXd Wc = sp.Wu.colwise() - w_mean;
  const MatrixXd Cw = Wc * Wc.transpose() / (N - 1);
  Eigen::SelfAdjointEigenSolver<MatrixXd> cw_eig(Cw);
  const MatrixXd R = cw_eig.eigenvectors() *
                     cw_eig.eigenvalues().cwiseMax(0).cwiseSqrt().asDiagonal() *
                     cw_eig.eigenvectors().transpose();
  const MatrixXd G = b.D.transpose() * b.D;
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(R * G * R);
  sp.lambda = eig.eigenvalues().reverse();
  const MatrixXd U = eig.eigenvectors().rowwise().reverse();
  if (S > T)
    return Error("makehuman build: " + std::to_string(S) + " components asked, only " +
                 std::to_string(T) + " targets vary");
  sp.dirs = b.D * R * U.leftCols(S);    // [3V, S], one SD each
  sp.jdirs = b.DJ * R * U.leftCols(S);  // [3J, S]
  sp.mean = b.base + b.D * w_mean;
  sp.mean_j = b.base_j + b.DJ * w_mean;
  return sp;
}

// Soles at y = 0: the mean body is lifted, each component keeps its sole height; each
// component's sign is fixed so that the build is deterministic.
void groundAndOrientComponents(ShapeSpace* sp, int V, int J) {
  VectorXd& mean = sp->mean;
  MatrixXd& dirs = sp->dirs;
  MatrixXd& jdirs = sp->jdirs;
  const int S = static_cast<int>(dirs.cols());
  double min_y = 1e9;
  for (int v = 0; v < V; ++v) min_y = std::min(min_y, mean[3 * v + 1]);
  std::vector<int> sole;
  for (int v = 0; v < V; ++v) {
    if (mean[3 * v + 1] < min_y + 0.005) sole.push_back(v);
  }
  auto lift = [&](VectorXd* x, int n, double dy) {
    for (int i = 0; i < n; ++i) (*x)[3 * i + 1] -= dy;
  };
  lift(&mean, V, min_y), lift(&sp->mean_j, J, min_y);
  int top = 0;
  for (int v = 0; v < V; ++v) {
    if (mean[3 * v + 1] > mean[3 * top + 1]) top = v;
  }
  for (int s = 0; s < S; ++s) {
    double dy = 0;
    for (int v : sole) dy += dirs(3 * v + 1, s) / sole.size();
    for (int v = 0; v < V; ++v) dirs(3 * v + 1, s) -= dy;
    for (int j = 0; j < J; ++j) jdirs(3 * j + 1, s) -= dy;
    // Sign: +1 SD makes the body taller (or, if stature hardly changes, moves the largest
    // displacement positive), so the build is deterministic.
    double sign = dirs(3 * top + 1, s);
    if (std::abs(sign) < 1e-4) {
      Eigen::Index i = 0;
      dirs.col(s).cwiseAbs().maxCoeff(&i);
      sign = dirs(i, s);
    }
    if (sign < 0) dirs.col(s) *= -1, jdirs.col(s) *= -1;
  }
}

// Variance explained and statures (metres) of the mean, of +-3 SD per component and of the
// sampled population (its first 500 adults).
void measureShapeSpace(const ShapeSpace& sp, const TargetBasis& b, int V, int N,
                       MakeHumanBuildStats* st) {
  const int S = static_cast<int>(sp.dirs.cols());
  const double total = sp.lambda.cwiseMax(0).sum();
  double cum = 0;
  for (int s = 0; s < S; ++s)
    st->variance_explained.push_back((cum += std::max(0.0, sp.lambda[s])) / total);
  auto stature = [&](const VectorXd& x) {
    double lo = 1e9, hi = -1e9;
    for (int v = 0; v < V; ++v) lo = std::min(lo, x[3 * v + 1]), hi = std::max(hi, x[3 * v + 1]);
    return hi - lo;
  };
  st->mean_stature = stature(sp.mean);
  for (int s = 0; s < S; ++s) {
    st->stature_minus3.push_back(stature(sp.mean - 3 * sp.dirs.col(s)));
    st->stature_plus3.push_back(stature(sp.mean + 3 * sp.dirs.col(s)));
  }
  std::vector<double> h;
  for (int n = 0; n < std::min(N, 500); ++n) h.push_back(stature(b.base + b.D * sp.Wu.col(n)));
  std::sort(h.begin(), h.end());
  st->population_stature_p1 = h[static_cast<std::size_t>(0.01 * (h.size() - 1))];
  st->population_stature_p99 = h[static_cast<std::size_t>(0.99 * (h.size() - 1))];
}

}  // namespace mojo::engine::makehuman
