#include "engine/body/makehuman_body.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "engine/body/makehuman_files.h"
#include "engine/io/file_io.h"
#include "engine/motion/amass_reader.h"

namespace mojo::engine {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kDecimetre = 0.1;  // MakeHuman units -> metres

// Which default-rig bones drive each of the 52 joints (SOURCE.md 7.4): the joint sits at the
// mean of the drivers' head joints; every other bone gives its weights to its nearest driving
// ancestor.
struct JointDrivers {
  const char* joint;  // SMPL name (fingers: the finger's name; smplhJointNames() has the full one)
  std::vector<std::string> drivers;
};

std::vector<JointDrivers> jointDrivers() {
  std::vector<JointDrivers> d = {
      {"pelvis", {"spine05", "root"}},
      {"left_hip", {"upperleg01.L"}},
      {"right_hip", {"upperleg01.R"}},
      {"spine1", {"spine04"}},
      {"left_knee", {"lowerleg01.L"}},
      {"right_knee", {"lowerleg01.R"}},
      {"spine2", {"spine02"}},
      {"left_ankle", {"foot.L"}},
      {"right_ankle", {"foot.R"}},
      {"spine3", {"spine01"}},
      {"left_foot", {"toe1-1.L", "toe2-1.L", "toe3-1.L", "toe4-1.L", "toe5-1.L"}},
      {"right_foot", {"toe1-1.R", "toe2-1.R", "toe3-1.R", "toe4-1.R", "toe5-1.R"}},
      {"neck", {"neck01"}},
      {"left_collar", {"clavicle.L"}},
      {"right_collar", {"clavicle.R"}},
      {"head", {"head"}},
      {"left_shoulder", {"upperarm01.L"}},
      {"right_shoulder", {"upperarm01.R"}},
      {"left_elbow", {"lowerarm01.L"}},
      {"right_elbow", {"lowerarm01.R"}},
      {"left_wrist", {"wrist.L"}},
      {"right_wrist", {"wrist.R"}},
  };
  // SMPL-H finger order: index, middle, pinky, ring, thumb; MakeHuman fingers 2, 3, 5, 4, 1.
  const std::pair<const char*, int> fingers[] = {
      {"index", 2}, {"middle", 3}, {"pinky", 5}, {"ring", 4}, {"thumb", 1}};
  for (const char* side : {"left", "right"}) {
    const std::string suffix = std::string(side) == "left" ? ".L" : ".R";
    for (const auto& [name, mh] : fingers) {
      for (int k = 1; k <= 3; ++k)
        d.push_back({name, {"finger" + std::to_string(mh) + "-" + std::to_string(k) + suffix}});
    }
  }
  return d;
}

template <typename T>
Expected<T> readParsed(const std::string& path,
                       Expected<T> (*parse)(const std::string&, const std::string&, int), int n) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readFile(path));
  return parse(text, path, n);
}

// A joint position as a linear function of the full mesh's vertices: (vertex, coefficient).
using LinearPoint = std::vector<std::pair<int, double>>;

Eigen::Vector3d evalPoint(const LinearPoint& p, const std::vector<Eigen::Vector3d>& v) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (const auto& [i, c] : p) x += c * v[i];
  return x;
}

struct Inputs {
  MakeHumanMesh mesh;
  std::vector<MakeHumanTarget> targets;
  MakeHumanSkeleton skeleton;
  MakeHumanWeights weights;
  int body_vertices = 0;
};

Expected<Inputs> readInputs(const std::string& dir) {
  Inputs in;
  const std::string obj = dir + "/3dobjs/base.obj.gz";
  MOJO_ASSIGN_OR_RETURN(std::string obj_text, readFile(obj));
  MOJO_ASSIGN_OR_RETURN(in.mesh, parseMakeHumanObj(obj_text, obj));
  const int V = static_cast<int>(in.mesh.vertices.size());
  const std::string groups_path = dir + "/mesh_metadata/basemesh_vertex_groups.json";
  MOJO_ASSIGN_OR_RETURN(std::string groups_text, readFile(groups_path));
  MOJO_ASSIGN_OR_RETURN(MakeHumanVertexGroups groups,
                        parseMakeHumanVertexGroups(groups_text, groups_path));
  auto body = groups.find("body");
  if (body == groups.end() || body->second.size() != 1 || body->second[0].first != 0 ||
      body->second[0].second >= V)
    return Error(groups_path + ": expected one 'body' range starting at vertex 0");
  in.body_vertices = body->second[0].second + 1;
  const std::string skel_path = dir + "/rigs/default/default.mhskel";
  MOJO_ASSIGN_OR_RETURN(in.skeleton,
                        readParsed<MakeHumanSkeleton>(skel_path, parseMakeHumanSkeleton, V));
  std::string weights_path = dir + "/rigs/default/default_weights.mhw.gz";
  if (!fs::exists(weights_path)) weights_path = dir + "/rigs/default/default_weights.mhw";
  MOJO_ASSIGN_OR_RETURN(in.weights,
                        readParsed<MakeHumanWeights>(weights_path, parseMakeHumanWeights, V));
  // Targets: every *.target(.gz) under targets/, sorted by path for a deterministic build.
  const fs::path root = fs::path(dir) / "targets";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return Error(root.string() + ": no targets folder");
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    const std::string p = it->path().string();
    if (it->is_regular_file() && (p.size() > 7 && (p.rfind(".target") == p.size() - 7 ||
                                                   p.rfind(".target.gz") == p.size() - 10)))
      files.push_back(p);
  }
  if (ec) return Error(root.string() + ": " + ec.message());
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    MOJO_ASSIGN_OR_RETURN(std::string text, readFile(f));
    MOJO_ASSIGN_OR_RETURN(MakeHumanTarget t, parseMakeHumanTarget(text, f, V));
    t.name = fs::relative(f, root).string();
    in.targets.push_back(std::move(t));
  }
  if (in.targets.empty()) return Error(root.string() + ": no .target files");
  return in;
}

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

// The 52 joints as linear functions of the full mesh, and every rig bone's joint (the joint of
// its nearest driving ancestor) for the skinning weights.
struct JointRig {
  std::vector<LinearPoint> joint_points;  // [J], over the full mesh's vertices
  std::map<std::string, int> bone_joint;  // rig bone -> joint
};

Expected<JointRig> mapJointsToRig(const Inputs& in, const std::string& dir, int J) {
  const std::vector<JointDrivers> drivers = jointDrivers();
  JointRig rig;
  rig.joint_points.resize(J);
  std::map<std::string, int> driven;  // driver bone -> joint
  for (int j = 0; j < J; ++j) {
    int heads = 0;
    for (const std::string& bone : drivers[j].drivers) {
      const int b = in.skeleton.findBone(bone);
      if (b < 0) return Error(dir + "/rigs/default/default.mhskel: no bone '" + bone + "'");
      driven[bone] = j;
      if (bone == "root") continue;  // the pelvis sits at spine05's head, not root's
      ++heads;
    }
    for (const std::string& bone : drivers[j].drivers) {
      if (bone == "root") continue;
      const auto& ids = in.skeleton.joints.at(in.skeleton.bones[in.skeleton.findBone(bone)].head);
      for (int v : ids) rig.joint_points[j].emplace_back(v, 1.0 / (heads * ids.size()));
    }
  }
  for (const auto& bone : in.skeleton.bones) {
    std::string b = bone.name;
    while (!driven.count(b)) {
      b = in.skeleton.bones[in.skeleton.findBone(b)].parent;
      if (b.empty())
        return Error("makehuman build: bone '" + bone.name + "' has no driving ancestor");
    }
    rig.bone_joint[bone.name] = driven[b];
  }
  return rig;
}

// Target weights of the sampled adult phenotypes: the first `samples` columns feed the PCA, the
// last `check_samples` measure the regressor.
struct PhenotypeSamples {
  MatrixXd W;             // [T_all, N + C], every target
  std::vector<int> used;  // [T], targets with a weight in some sample and offsets
};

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

// The base mesh and the used targets' offsets, metres: shapes = base + D w, joints = base_j + DJ w.
struct TargetBasis {
  MatrixXd D, DJ;         // body-vertex offsets [3V, T], joint offsets [3J, T]
  VectorXd base, base_j;  // base body vertices [3V], base joints [3J]
};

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

// The PCA's result: the mean body and S components of one SD each, for vertices and joints.
struct ShapeSpace {
  MatrixXd Wu;            // [T, N] the PCA samples' weights of the used targets
  VectorXd lambda;        // [T] component variances, largest first
  MatrixXd dirs, jdirs;   // [3V, S], [3J, S]
  VectorXd mean, mean_j;  // [3V], [3J]
};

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

// Skinning weights [V, J] row-major: the rig's weights merged per joint over the body vertices,
// normalised, tiny weights (<= 1e-4) dropped.
Expected<std::vector<double>> skinningWeights(const Inputs& in,
                                              const std::map<std::string, int>& bone_joint,
                                              const std::string& dir, int V, int J) {
  std::vector<double> weights(static_cast<std::size_t>(V) * J, 0.0);
  for (const auto& [bone, list] : in.weights) {
    auto it = bone_joint.find(bone);
    if (it == bone_joint.end())
      return Error(dir + "/rigs/default: the weights name bone '" + bone +
                   "', which the skeleton lacks");
    for (const auto& [v, w] : list) {
      if (v < V) weights[static_cast<std::size_t>(v) * J + it->second] += w;
    }
  }
  for (int v = 0; v < V; ++v) {
    double* row = weights.data() + static_cast<std::size_t>(v) * J;
    double sum = 0;
    for (int j = 0; j < J; ++j) sum += row[j];
    if (sum <= 0) {
      row[0] = 1;  // MakeHuman gives unweighted vertices to the root
      continue;
    }
    double kept = 0;
    for (int j = 0; j < J; ++j) {
      row[j] /= sum;
      if (row[j] <= 1e-4) row[j] = 0;
      kept += row[j];
    }
    for (int j = 0; j < J; ++j) row[j] /= kept;
  }
  return weights;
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

// Faces and UVs: body quads split along their 0-2 diagonal; UVs per corner kept.
Status appendBodyFaces(const Inputs& in, const std::string& dir, int V, BodyModelArrays* a) {
  for (std::size_t f = 0; f < in.mesh.faces.size(); ++f) {
    const auto& q = in.mesh.faces[f];
    const auto& t = in.mesh.uv_faces[f];
    if (*std::max_element(q.begin(), q.end()) >= V) continue;
    if (*std::min_element(q.begin(), q.end()) < 0 || *std::min_element(t.begin(), t.end()) < 0)
      return Error(dir + "/3dobjs/base.obj.gz: a body face has no texture coordinates");
    for (std::size_t c = 1; c + 1 < q.size(); ++c) {
      for (std::size_t k : {std::size_t(0), c, c + 1}) {
        a->faces.push_back(q[k]);
        a->uv_faces.push_back(t[k]);
      }
    }
  }
  for (const auto& uv : in.mesh.uvs) a->uvs.push_back(uv.x()), a->uvs.push_back(uv.y());
  return Status();
}

// The shape space into the model's arrays: template [3V], shapedirs [3V, S] row-major.
void storeShapeSpace(const ShapeSpace& sp, int V, BodyModelArrays* a) {
  const int S = static_cast<int>(sp.dirs.cols());
  a->v_template.assign(sp.mean.data(), sp.mean.data() + 3 * V);
  a->shapedirs.resize(static_cast<std::size_t>(3) * V * S);
  for (int r = 0; r < 3 * V; ++r) {
    for (int s = 0; s < S; ++s) a->shapedirs[static_cast<std::size_t>(r) * S + s] = sp.dirs(r, s);
  }
}

// The lines `mojo body build` prints.
std::vector<std::string> buildReport(const MakeHumanBody& out, const MakeHumanBuildOptions& options,
                                     int T_all) {
  const MakeHumanBuildStats& st = out.stats;
  const BodyModelArrays& a = out.arrays;
  const int V = a.num_vertices, J = a.num_joints, S = a.num_shapes;
  const int N = options.samples, C = options.check_samples, T = st.targets_used;
  std::vector<std::string> report;
  auto mm = [](double m) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", m * 1000);
    return std::string(b);
  };
  char line[256];
  std::snprintf(line, sizeof line, "%d vertices, %zu triangles, %d joints, %d shape components", V,
                a.faces.size() / 3, J, S);
  report.push_back(line);
  std::snprintf(line, sizeof line,
                "%d adult phenotypes sampled (%.0f-%.0f years), %d of %d targets used", N,
                options.population.min_age_years, options.population.max_age_years, T, T_all);
  report.push_back(line);
  std::snprintf(line, sizeof line,
                "variance explained: %.2f %% (1 component), %.2f %% (%d), %.3f %% (%d)",
                100 * st.variance_explained[0], 100 * st.variance_explained[std::min(S, 10) - 1],
                std::min(S, 10), 100 * st.variance_explained.back(), S);
  report.push_back(line);
  std::snprintf(line, sizeof line,
                "stature: mean %.3f m; component 1 at -3 / +3 SD: %.3f / %.3f m; population p1-p99 "
                "%.3f-%.3f m",
                st.mean_stature, st.stature_minus3[0], st.stature_plus3[0],
                st.population_stature_p1, st.population_stature_p99);
  report.push_back(line);
  report.push_back("joint regressor (" + std::to_string(options.regressor_vertices) +
                   " vertices a joint): RMS over the shape space " +
                   mm(st.regressor_rms_shape_space) + " mm (worst joint " +
                   mm(st.regressor_max_shape_space) + " mm); on " + std::to_string(C) +
                   " held-out phenotypes mean " + mm(st.regressor_mean_phenotypes) + " mm, max " +
                   mm(st.regressor_max_phenotypes) + " mm (" + st.regressor_worst_joint + ")");
  return report;
}

}  // namespace

const std::vector<std::string>& smplhJointNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> n = smplBodyJointNames();
    for (const char* side : {"left", "right"}) {
      for (const char* f : {"index", "middle", "pinky", "ring", "thumb"}) {
        for (int k = 1; k <= 3; ++k) n.push_back(std::string(side) + "_" + f + std::to_string(k));
      }
    }
    return n;
  }();
  return kNames;
}

const std::vector<int>& smplhParents() {
  static const std::vector<int> kParents = [] {
    std::vector<int> p = smplBodyParents();
    for (int wrist : {20, 21}) {
      for (int f = 0; f < 5; ++f) {
        const int first = static_cast<int>(p.size());
        p.push_back(wrist), p.push_back(first), p.push_back(first + 1);
      }
    }
    return p;
  }();
  return kParents;
}

Status MakeHumanBuildOptions::validate() const {
  if (num_shapes < 1 || num_shapes > 64)
    return Error("makehuman build: num_shapes must be 1 to 64");
  if (samples < 100 || samples > 1000000)
    return Error("makehuman build: samples must be 100 to 1,000,000");
  if (check_samples < 1 || check_samples > 100000)
    return Error("makehuman build: check_samples must be 1 to 100,000");
  if (regressor_vertices < 4 || regressor_vertices > 512)
    return Error("makehuman build: regressor_vertices must be 4 to 512");
  if (!(regressor_ridge >= 0)) return Error("makehuman build: regressor_ridge must be >= 0");
  return population.validate();
}

Expected<MakeHumanBody> buildMakeHumanBody(const std::string& dir,
                                           const MakeHumanBuildOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_ASSIGN_OR_RETURN(Inputs in, readInputs(dir));
  const int V = in.body_vertices, S = options.num_shapes;
  const int N = options.samples, C = options.check_samples;
  const int J = static_cast<int>(smplhJointNames().size());
  const int T_all = static_cast<int>(in.targets.size());

  MOJO_ASSIGN_OR_RETURN(JointRig rig, mapJointsToRig(in, dir, J));
  MOJO_ASSIGN_OR_RETURN(PhenotypeSamples samples, samplePhenotypes(in, options));
  const TargetBasis basis = targetBasis(in, rig.joint_points, samples.used, V);
  MOJO_ASSIGN_OR_RETURN(ShapeSpace space, shapeSpacePca(samples, basis, N, S));
  groundAndOrientComponents(&space, V, J);

  MakeHumanBody out;
  MakeHumanBuildStats& st = out.stats;
  st.targets_used = static_cast<int>(samples.used.size());
  measureShapeSpace(space, basis, V, N, &st);
  MOJO_ASSIGN_OR_RETURN(std::vector<double> weights,
                        skinningWeights(in, rig.bone_joint, dir, V, J));
  MOJO_ASSIGN_OR_RETURN(std::vector<double> regressor,
                        jointRegressor(space, weights, options, V, J, &st));
  measureRegressorOnHeldOut(regressor, samples, basis, N, C, V, J, &st);

  BodyModelArrays& a = out.arrays;
  MOJO_RETURN_IF_ERROR(appendBodyFaces(in, dir, V, &a));
  a.kind = BodyKind::kMakeHuman;
  a.name = "mojo-makehuman";
  a.num_vertices = V;
  a.num_joints = J;
  a.num_shapes = S;
  storeShapeSpace(space, V, &a);
  a.j_regressor = std::move(regressor);
  a.weights = std::move(weights);
  a.parents = smplhParents();
  a.joint_names = smplhJointNames();
  out.report = buildReport(out, options, T_all);
  return out;
}

}  // namespace mojo::engine
