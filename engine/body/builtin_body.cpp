#include "engine/body/builtin_body.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>

#include "engine/body/builtin_anatomy.h"
#include "engine/body/builtin_mesh.h"
#include "engine/motion/amass_reader.h"

namespace mojo::engine {
namespace {

using builtin::Anatomy;
using builtin::ellipsoidScale;
using builtin::field;
using builtin::kJoints;
using builtin::kLFingers1;
using builtin::kLThumb1;
using builtin::kLWrist;
using builtin::kRFingers1;
using builtin::kRThumb1;
using builtin::kRWrist;
using builtin::kShapes;
using builtin::meanAnatomy;
using builtin::Mesh;
using builtin::neighbours;
using builtin::Prim;
using builtin::radiusScale;
using builtin::surfaceNets;
using builtin::taubinSmooth;
using builtin::transformPoint;
using builtin::Vec3;

// Positions of the mesh vertices under shape parameters q, from their local coordinates on the
// primitives they belong to (weights per primitive).
std::vector<Vec3> deformVertices(
    const Mesh& mesh, const std::vector<Prim>& mean_prims,
    const std::vector<std::vector<std::pair<int, double>>>& vertex_prims,
    const std::array<double, kShapes>& q) {
  std::vector<Prim> prims = mean_prims;
  for (Prim& p : prims) {
    p.a.p = transformPoint(p.a, q);
    p.b.p = transformPoint(p.b, q);
    double s = radiusScale(p.girth, q);
    p.r1 *= s, p.r2 *= s;
    if (!p.cone) p.radii = p.radii.cwiseProduct(ellipsoidScale(p, q));
  }
  std::vector<Vec3> out(mesh.vertices.size(), Vec3::Zero());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& x = mesh.vertices[v];
    for (const auto& [i, w] : vertex_prims[v]) {
      const Prim& m0 = mean_prims[i];
      const Prim& m1 = prims[i];
      Vec3 moved;
      if (m0.cone) {
        Vec3 ab = m0.b.p - m0.a.p;
        double t = std::clamp((x - m0.a.p).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        Vec3 axis0 = m0.a.p + t * ab, axis1 = m1.a.p + t * (m1.b.p - m1.a.p);
        double r0 = m0.r1 + t * (m0.r2 - m0.r1), r1 = m1.r1 + t * (m1.r2 - m1.r1);
        moved = axis1 + (x - axis0) * (r1 / r0);
      } else {
        moved = m1.a.p + (x - m0.a.p).cwiseProduct(m1.radii.cwiseQuotient(m0.radii));
      }
      out[v] += w * moved;
    }
  }
  return out;
}

struct MarkerTarget {
  const char* name;  // left-side name (or centre); the right side mirrors x
  double x, y, z;
  bool mirrored;
  bool cmu41, ssm2;
};

// Anatomical landmark targets on the mean body (metres, left side); the marker is the nearest
// vertex. Informed by the MoSh marker descriptions (head markers at the temples above the brows
// and the back of the head, C7 at the base of the neck, heels behind the ankles, ...).
const std::vector<MarkerTarget>& markerTargets() {
  static const std::vector<MarkerTarget> k = {
      {"C7", 0, 1.47, -0.09, false, true, true},
      {"CLAV", 0, 1.41, 0.06, false, true, true},
      {"STRN", 0, 1.27, 0.12, false, true, true},
      {"T8", 0, 1.28, -0.13, false, false, true},
      {"T10", 0, 1.17, -0.12, false, true, false},
      {"MBLLY", 0, 0.99, 0.13, false, false, true},
      {"FHD", 0.045, 1.67, 0.085, true, true, true},
      {"BHD", 0.055, 1.66, -0.085, true, true, true},
      {"CHEECK", 0.045, 1.58, 0.085, true, false, true},
      {"SHO", 0.17, 1.475, -0.01, true, true, true},
      {"UPA", 0.30, 1.46, -0.02, true, true, false},
      {"BCEP", 0.31, 1.42, 0.05, true, false, true},
      {"ELB", 0.445, 1.42, -0.065, true, true, true},
      {"ELBIN", 0.445, 1.40, 0.04, true, false, true},
      {"FRM", 0.54, 1.445, -0.03, true, true, false},
      {"FRM2", 0.58, 1.42, -0.045, true, false, true},
      {"IWR", 0.69, 1.42, 0.03, true, true, true},
      {"OWR", 0.69, 1.42, -0.045, true, true, true},
      {"FIN", 0.85, 1.43, -0.01, true, true, true},
      {"THMB", 0.765, 1.40, 0.065, true, false, true},
      {"BAK", 0.10, 1.33, -0.12, true, false, true},
      {"BSH", 0.16, 1.40, -0.08, true, false, true},
      {"BUST", 0.09, 1.26, 0.12, true, false, true},
      {"FWT", 0.10, 1.00, 0.10, true, true, true},
      {"BWT", 0.08, 1.00, -0.11, true, true, true},
      {"NWST", 0.15, 1.08, 0.0, true, false, true},
      {"BUM", 0.09, 0.86, -0.13, true, false, true},
      {"THI", 0.17, 0.72, 0.0, true, true, true},
      {"FTHI", 0.12, 0.70, 0.08, true, false, true},
      {"FTHIIN", 0.05, 0.64, 0.06, true, false, true},
      {"KNE", 0.145, 0.49, 0.0, true, true, true},
      {"KNI", 0.045, 0.49, 0.0, true, false, true},
      {"SHN", 0.13, 0.32, 0.02, true, true, false},
      {"TIB", 0.13, 0.22, -0.02, true, false, true},
      {"ANK", 0.14, 0.085, -0.025, true, true, true},
      {"HEE", 0.10, 0.035, -0.10, true, true, true},
      {"TOE", 0.11, 0.02, 0.19, true, true, true},
      {"MT1", 0.075, 0.02, 0.11, true, false, true},
      {"MT5", 0.14, 0.02, 0.08, true, true, true},
      {"RSTBEEF", 0.14, 0.02, 0.11, true, false, true},
  };
  return k;
}

// SSM2-67 in MOJO's order and CMU-41 in alphabetical order (the order of formats.md section 4).
const std::vector<std::string>& ssm2Order() {
  static const std::vector<std::string> k = {
      "C7",    "CLAV",     "LANK",  "LFWT",   "LBAK",    "LBCEP", "LBSH",    "LBUM",
      "LBUST", "LCHEECK",  "LELB",  "LELBIN", "LFIN",    "LFRM2", "LFTHI",   "LFTHIIN",
      "LHEE",  "LIWR",     "LKNE",  "LKNI",   "LMT1",    "LMT5",  "LNWST",   "LOWR",
      "LBWT",  "LRSTBEEF", "LSHO",  "LTHI",   "LTHMB",   "LTIB",  "LTOE",    "MBLLY",
      "RANK",  "RFWT",     "RBAK",  "RBCEP",  "RBSH",    "RBUM",  "RBUSTLO", "RCHEECK",
      "RELB",  "RELBIN",   "RFIN",  "RFRM2",  "RFRM2IN", "RFTHI", "RFTHIIN", "RHEE",
      "RKNE",  "RKNI",     "RMT1",  "RMT5",   "RNWST",   "ROWR",  "RBWT",    "RRSTBEEF",
      "RSHO",  "RTHI",     "RTHMB", "RTIB",   "RTOE",    "STRN",  "T8",      "LFHD",
      "LBHD",  "RFHD",     "RBHD"};
  return k;
}

// Primitive influences per vertex (soft-min, 8 mm), kept where they matter (> 1e-3), normalised.
using VertexPrims = std::vector<std::vector<std::pair<int, double>>>;

VertexPrims vertexPrimInfluences(const std::vector<Prim>& prims, const Mesh& mesh) {
  const int V = static_cast<int>(mesh.vertices.size());
  VertexPrims vertex_prims(V);
  std::vector<double> w;
  for (int v = 0; v < V; ++v) {
    field(prims, mesh.vertices[v], 0.008, &w);
    double sum = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w[i] > 1e-3) vertex_prims[v].emplace_back(static_cast<int>(i), w[i]), sum += w[i];
    }
    for (auto& [i, x] : vertex_prims[v]) x /= sum;
  }
  return vertex_prims;
}

// Shape directions [V * 3, kShapes] row-major: central differences of the analytic deformation
// at +-1 SD, metres per SD.
std::vector<double> shapeDirections(const Mesh& mesh, const std::vector<Prim>& prims,
                                    const VertexPrims& vertex_prims) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<double> shapedirs(static_cast<std::size_t>(V) * 3 * kShapes, 0.0);
  for (int s = 0; s < kShapes; ++s) {
    std::array<double, kShapes> plus{}, minus{};
    plus[s] = 1, minus[s] = -1;
    auto vp = deformVertices(mesh, prims, vertex_prims, plus);
    auto vm = deformVertices(mesh, prims, vertex_prims, minus);
    for (int v = 0; v < V; ++v) {
      for (int k = 0; k < 3; ++k)
        shapedirs[(static_cast<std::size_t>(v) * 3 + k) * kShapes + s] =
            0.5 * (vp[v][k] - vm[v][k]);
    }
  }
  return shapedirs;
}

// Skinning weights [V, kJoints] row-major: primitive influences summed per owning joint (wider
// soft-min, 14 mm), smoothed over the mesh, the four largest kept and normalised.
std::vector<double> skinningWeights(const std::vector<Prim>& prims, const Mesh& mesh,
                                    const std::vector<std::vector<int>>& nb, int smoothing) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<std::array<double, kJoints>> jw(V);
  std::vector<double> w;
  for (int v = 0; v < V; ++v) {
    jw[v].fill(0.0);
    field(prims, mesh.vertices[v], 0.014, &w);
    for (std::size_t i = 0; i < w.size(); ++i) jw[v][prims[i].owner] += w[i];
  }
  for (int it = 0; it < smoothing; ++it) {
    auto next = jw;
    for (int v = 0; v < V; ++v) {
      for (int j = 0; j < kJoints; ++j) {
        double mean = 0;
        for (int n : nb[v]) mean += jw[n][j];
        next[v][j] = 0.5 * jw[v][j] + 0.5 * mean / std::max<std::size_t>(1, nb[v].size());
      }
    }
    jw.swap(next);
  }
  std::vector<double> weights(static_cast<std::size_t>(V) * kJoints, 0.0);
  for (int v = 0; v < V; ++v) {
    std::array<int, kJoints> order;
    for (int j = 0; j < kJoints; ++j) order[j] = j;
    std::partial_sort(order.begin(), order.begin() + 4, order.end(),
                      [&](int x, int y) { return jw[v][x] > jw[v][y]; });
    double sum = 0;
    for (int k = 0; k < 4; ++k) sum += jw[v][order[k]];
    for (int k = 0; k < 4; ++k) {
      double x = jw[v][order[k]] / sum;
      if (x > 1e-3) weights[static_cast<std::size_t>(v) * kJoints + order[k]] = x;
    }
    double total = 0;
    for (int j = 0; j < kJoints; ++j) total += weights[static_cast<std::size_t>(v) * kJoints + j];
    for (int j = 0; j < kJoints; ++j) weights[static_cast<std::size_t>(v) * kJoints + j] /= total;
  }
  return weights;
}

// One joint's ring of vertices: those skinned to the joint, its parent or its children
// (influence > 0.3), nearest first; at least 8, at most 60. Empty when fewer than 8 exist.
std::vector<int> jointRing(const BodyModelArrays& a, const Mesh& mesh, const Vec3& c, int j,
                           double* dmin) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<std::pair<double, int>> cand;
  for (int v = 0; v < V; ++v) {
    double infl = a.weights[static_cast<std::size_t>(v) * kJoints + j];
    if (a.parents[j] >= 0) infl += a.weights[static_cast<std::size_t>(v) * kJoints + a.parents[j]];
    for (int ch = 0; ch < kJoints; ++ch) {
      if (a.parents[ch] == j) infl += a.weights[static_cast<std::size_t>(v) * kJoints + ch];
    }
    if (infl > 0.3) cand.emplace_back((mesh.vertices[v] - c).norm(), v);
  }
  std::sort(cand.begin(), cand.end());
  if (cand.size() < 8) return {};
  *dmin = cand[0].first;
  std::vector<int> ring;
  for (const auto& [d, v] : cand) {
    if (d < 1.6 * *dmin + 0.015 || ring.size() < 8) ring.push_back(v);
    if (ring.size() >= 60) break;
  }
  return ring;
}

// Joint regressor [kJoints, V] row-major: per joint Gaussian weights over its ring, corrected to
// reproduce the joint exactly (and sum to 1).
Expected<std::vector<double>> jointRegressor(const BodyModelArrays& a, const Mesh& mesh,
                                             const Anatomy& anatomy) {
  const int V = static_cast<int>(mesh.vertices.size());
  std::vector<double> regressor(static_cast<std::size_t>(kJoints) * V, 0.0);
  for (int j = 0; j < kJoints; ++j) {
    const Vec3& c = anatomy.joints[j];
    double dmin = 0;
    const std::vector<int> ring = jointRing(a, mesh, c, j, &dmin);
    if (ring.empty())
      return Error("builtin body: too few vertices around joint " + a.joint_names[j]);
    const int n = static_cast<int>(ring.size());
    Eigen::VectorXd w0(n);
    const double sigma = dmin + 0.01;
    for (int i = 0; i < n; ++i)
      w0[i] = std::exp(-std::pow((mesh.vertices[ring[i]] - c).norm() / sigma, 2));
    w0 /= w0.sum();
    Eigen::MatrixXd A(4, n);
    for (int i = 0; i < n; ++i) A.col(i) << mesh.vertices[ring[i]], 1.0;
    Eigen::Vector4d b(c.x(), c.y(), c.z(), 1.0);
    Eigen::VectorXd wr = w0 + A.transpose() * (A * A.transpose()).ldlt().solve(b - A * w0);
    for (int i = 0; i < n; ++i) regressor[static_cast<std::size_t>(j) * V + ring[i]] = wr[i];
  }
  return regressor;
}

int nearestVertex(const Mesh& mesh, const Vec3& target) {
  int best = 0;
  double bd = 1e9;
  for (int v = 0; v < static_cast<int>(mesh.vertices.size()); ++v) {
    double d = (mesh.vertices[v] - target).squaredNorm();
    if (d < bd) bd = d, best = v;
  }
  return best;
}

// Markers: the vertex nearest to each landmark target, by marker name (L/R prefixed when
// mirrored), plus SSM2's RBUSTLO and RFRM2IN.
std::map<std::string, int> markerVertices(const Mesh& mesh) {
  std::map<std::string, int> marker_vertex;
  for (const MarkerTarget& t : markerTargets()) {
    for (int side : {1, -1}) {
      if (!t.mirrored && side < 0) continue;
      Vec3 target(side * t.x, t.y, t.z);
      std::string name = t.mirrored ? std::string(side > 0 ? "L" : "R") + t.name : t.name;
      marker_vertex[name] = nearestVertex(mesh, target);
    }
  }
  marker_vertex["RBUSTLO"] = marker_vertex["RBUST"];
  marker_vertex["RFRM2IN"] = nearestVertex(mesh, Vec3(-0.58, 1.40, 0.03));
  return marker_vertex;
}

MarkerLayout makeLayout(const std::map<std::string, int>& marker_vertex, const std::string& name,
                        const std::vector<std::string>& order) {
  MarkerLayout l;
  l.name = name;
  l.surface_model_type = "mojo-builtin";
  for (const auto& m : order) {
    l.names.push_back(m);
    l.vertex_ids.push_back(marker_vertex.at(m));
  }
  return l;
}

// CMU-41's marker names in alphabetical order.
std::vector<std::string> cmu41Order() {
  std::vector<std::string> cmu;
  for (const MarkerTarget& t : markerTargets()) {
    if (!t.cmu41) continue;
    if (t.mirrored) {
      cmu.push_back(std::string("L") + t.name);
      cmu.push_back(std::string("R") + t.name);
    } else {
      cmu.push_back(t.name);
    }
  }
  cmu.push_back("RBAK");  // CMU-41 has RBAK (the asymmetric back marker) but no LBAK
  std::sort(cmu.begin(), cmu.end());
  return cmu;
}

std::vector<std::string> buildReport(const BuiltinBody& out, const Mesh& mesh,
                                     const BuiltinBodyOptions& options) {
  std::vector<std::string> report;
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "mesh: %d vertices, %zu triangles (grid %.4g m, %d smoothing passes)",
                static_cast<int>(mesh.vertices.size()), mesh.faces.size(), options.grid,
                options.smoothing_iterations);
  report.push_back(buf);
  report.push_back("joints: " + std::to_string(kJoints) +
                   " (22 SMPL body joints + thumb1/2, fingers1/2 per hand)");
  report.push_back("shape directions: " + std::to_string(kShapes) + ", markers: CMU41 " +
                   std::to_string(out.cmu41.size()) + ", SSM2_67 " +
                   std::to_string(out.ssm2_67.size()));
  return report;
}
}  // namespace

const std::vector<std::string>& builtinJointNames() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> n = smplBodyJointNames();
    for (const char* side : {"left", "right"}) {
      for (const char* j : {"thumb1", "thumb2", "fingers1", "fingers2"})
        n.push_back(std::string(side) + "_" + j);
    }
    return n;
  }();
  return k;
}

const std::vector<ShapeParameter>& builtinShapeParameters() {
  static const std::vector<ShapeParameter> k = {
      {"stature", "+4.5 % every length and girth (about +7.7 cm of height)"},
      {"mass", "+10 % girth of torso and limbs"},
      {"shoulder_breadth", "+1.8 cm between the shoulders, +4 % chest width"},
      {"hip_breadth", "+1.6 cm between the hips, +6 % pelvis width"},
      {"arm_length", "+3.5 % upper arm and forearm"},
      {"leg_length", "+4 % thigh and shin (about +3.1 cm of height)"},
      {"torso_length", "+4.5 % pelvis to shoulders (about +2.2 cm of height)"},
      {"head_size", "+6 % head"},
      {"chest_depth", "+10 % chest depth"},
      {"belly", "+15 % abdomen width and depth"},
      {"hand_size", "+7 % hands"},
      {"foot_size", "+7 % feet"},
  };
  return k;
}

const OptionTable<BuiltinBodyOptions>& builtinBodyOptionTable() {
  static const OptionTable<BuiltinBodyOptions> table = [] {
    using O = BuiltinBodyOptions;
    OptionTable<O> t("built-in body");
    t.number("grid", &O::grid, 0.006, 0.03, "M",
             "surface-net cell size in metres (vertex spacing)");
    t.integer("smoothing_iterations", &O::smoothing_iterations, 0, 100, "N",
              "Taubin smoothing passes")
        .withFlag("smoothing");
    t.integer("weight_smoothing", &O::weight_smoothing, 0, 100, "N",
              "Laplacian passes over the skinning weights");
    return t;
  }();
  return table;
}

Status BuiltinBodyOptions::validate() const { return builtinBodyOptionTable().checkRanges(*this); }

Expected<BuiltinBody> buildBuiltinBody(const BuiltinBodyOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  const Anatomy anatomy = meanAnatomy();
  const std::vector<Prim>& prims = anatomy.prims;
  const double blend = 0.014;  // smooth-union radius, metres
  Mesh mesh = surfaceNets(prims, options.grid, blend);
  auto nb = neighbours(mesh);
  taubinSmooth(&mesh, nb, options.smoothing_iterations, options.grid);
  const int V = static_cast<int>(mesh.vertices.size());
  const VertexPrims vertex_prims = vertexPrimInfluences(prims, mesh);

  BuiltinBody out;
  BodyModelArrays& a = out.arrays;
  a.kind = BodyKind::kBuiltin;
  a.name = "mojo-builtin";
  a.num_vertices = V;
  a.num_joints = kJoints;
  a.num_shapes = kShapes;
  a.joint_names = builtinJointNames();
  a.parents = {-1,      0,          0,       0,        1,       2,         3,       4,
               5,       6,          7,       8,        9,       9,         9,       12,
               13,      14,         16,      17,       18,      19,        kLWrist, kLThumb1,
               kLWrist, kLFingers1, kRWrist, kRThumb1, kRWrist, kRFingers1};
  for (const Vec3& p : mesh.vertices)
    a.v_template.insert(a.v_template.end(), {p.x(), p.y(), p.z()});
  for (const auto& f : mesh.faces) a.faces.insert(a.faces.end(), {f[0], f[1], f[2]});
  a.shapedirs = shapeDirections(mesh, prims, vertex_prims);
  a.weights = skinningWeights(prims, mesh, nb, options.weight_smoothing);
  MOJO_ASSIGN_OR_RETURN(a.j_regressor, jointRegressor(a, mesh, anatomy));

  const std::map<std::string, int> marker_vertex = markerVertices(mesh);
  out.cmu41 = makeLayout(marker_vertex, "CMU41", cmu41Order());
  out.ssm2_67 = makeLayout(marker_vertex, "SSM2_67", ssm2Order());
  out.report = buildReport(out, mesh, options);
  return out;
}

}  // namespace mojo::engine