// The built-in body: a closed, oriented, self-intersection-free surface of 5k-15k vertices,
// human proportions at the mean and across the shape space, markers where their names say,
// skinning that bends without collapsing, an exact joint regressor, determinism.
#include "engine/body/builtin_body.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "engine/body/body_model_file.h"
#include "engine/motion/rotation.h"
#include "tests/engine/body/marker_anatomy.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TriangleMesh posedMesh(const BodyPose& pose) {
  const BodyModel& model = test::builtinBody();
  TriangleMesh mesh;
  mesh.vertices = model.evaluate(pose)->vertices;
  const auto& f = model.arrays().faces;
  for (std::size_t i = 0; i < f.size(); i += 3) mesh.faces.emplace_back(f[i], f[i + 1], f[i + 2]);
  return mesh;
}

int joint(const std::string& name) {
  const auto& n = builtinJointNames();
  return static_cast<int>(std::find(n.begin(), n.end(), name) - n.begin());
}

TEST(BuiltinBody, ClosedOrientedManifoldOfTheRightSize) {
  const TriangleMesh mesh = posedMesh(test::builtinBody().restPose());
  const int V = static_cast<int>(mesh.vertices.size());
  EXPECT_GE(V, 5000);
  EXPECT_LE(V, 15000);
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : mesh.faces) {
    for (int e = 0; e < 3; ++e) ++directed[{f[e], f[(e + 1) % 3]}];
  }
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    // Every directed edge once, and its twin once: closed, manifold, consistently oriented.
    auto twin = directed.find({edge.second, edge.first});
    if (count != 1 || twin == directed.end() || twin->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0);
  const long E = static_cast<long>(directed.size() / 2), F = static_cast<long>(mesh.faces.size());
  EXPECT_EQ(V - E + F, 2) << "one closed surface of genus 0";
  double volume = 0;  // divergence theorem; positive = normals point outwards
  for (const auto& f : mesh.faces) {
    volume += mesh.vertices[f[0]].dot(mesh.vertices[f[1]].cross(mesh.vertices[f[2]])) / 6.0;
  }
  EXPECT_GT(volume, 0.05);  // m^3: an adult of about 55-90 kg
  EXPECT_LT(volume, 0.10);
}

// Segment-triangle crossing (Moller-Trumbore), used for the self-intersection test.
bool segmentHitsTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                         const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c) {
  Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a, h = d.cross(e2);
  double det = e1.dot(h);
  if (std::abs(det) < 1e-14) return false;
  Eigen::Vector3d s = p - a;
  double u = s.dot(h) / det;
  if (u < 0 || u > 1) return false;
  Eigen::Vector3d qq = s.cross(e1);
  double v = d.dot(qq) / det;
  if (v < 0 || u + v > 1) return false;
  double t = e2.dot(qq) / det;
  return t > 0 && t < 1;
}

TEST(BuiltinBody, NoSelfIntersectionsInTheRestPose) {
  const TriangleMesh mesh = posedMesh(test::builtinBody().restPose());
  const double cell = 0.03;
  std::map<std::array<int, 3>, std::vector<int>> grid;
  auto key = [&](const Eigen::Vector3d& p) {
    return std::array<int, 3>{static_cast<int>(std::floor(p.x() / cell)),
                              static_cast<int>(std::floor(p.y() / cell)),
                              static_cast<int>(std::floor(p.z() / cell))};
  };
  for (int t = 0; t < static_cast<int>(mesh.faces.size()); ++t) {
    Eigen::Vector3d c = (mesh.vertices[mesh.faces[t][0]] + mesh.vertices[mesh.faces[t][1]] +
                         mesh.vertices[mesh.faces[t][2]]) /
                        3;
    grid[key(c)].push_back(t);
  }
  int hits = 0;
  for (int t = 0; t < static_cast<int>(mesh.faces.size()); ++t) {
    const auto& ft = mesh.faces[t];
    Eigen::Vector3d c = (mesh.vertices[ft[0]] + mesh.vertices[ft[1]] + mesh.vertices[ft[2]]) / 3;
    auto k = key(c);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (int u : it->second) {
            if (u == t) continue;
            const auto& fu = mesh.faces[u];
            bool shares = false;
            for (int i = 0; i < 3; ++i) {
              for (int j = 0; j < 3; ++j) shares |= ft[i] == fu[j];
            }
            if (shares) continue;
            for (int e = 0; e < 3; ++e) {
              hits += segmentHitsTriangle(mesh.vertices[ft[e]], mesh.vertices[ft[(e + 1) % 3]],
                                          mesh.vertices[fu[0]], mesh.vertices[fu[1]],
                                          mesh.vertices[fu[2]]);
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(hits, 0);
}

struct Measures {
  double stature, hip_height, arm_span, shoulder_breadth, hip_breadth, head_height, arm_length;
};

Measures measure(const std::vector<double>& betas) {
  const BodyModel& model = test::builtinBody();
  BodyPose pose = model.restPose();
  for (std::size_t i = 0; i < betas.size(); ++i) pose.betas[i] = betas[i];
  auto out = model.evaluate(pose);
  double lo = 1e9, hi = -1e9, xl = 1e9, xh = -1e9;
  for (const auto& v : out->vertices)
    lo = std::min(lo, v.y()), hi = std::max(hi, v.y()), xl = std::min(xl, v.x()),
    xh = std::max(xh, v.x());
  const auto& j = out->joints;
  Measures m;
  m.stature = hi - lo;
  m.hip_height = j[joint("left_hip")].y() - lo;
  m.arm_span = xh - xl;
  m.shoulder_breadth = (j[joint("left_shoulder")] - j[joint("right_shoulder")]).norm();
  m.hip_breadth = (j[joint("left_hip")] - j[joint("right_hip")]).norm();
  m.head_height = hi - j[joint("neck")].y();
  m.arm_length = (j[joint("left_wrist")] - j[joint("left_shoulder")]).norm();
  return m;
}

// Ratios to stature of adult norms; `spread` widens the bands for the shape extremes (+-3 SD of
// a single parameter).
void expectHumanProportions(const Measures& m, const std::string& what, double spread = 1.0) {
  SCOPED_TRACE(what);
  EXPECT_NEAR(m.hip_height / m.stature, 0.50, 0.03 * spread);  // leg length ~ half of stature
  EXPECT_NEAR(m.arm_span / m.stature, 1.0, 0.05 * spread);     // arm span ~ stature
  EXPECT_NEAR(m.shoulder_breadth / m.stature, 0.20,
              0.025 * spread);  // shoulder joints ~ 0.2 stature
  EXPECT_NEAR(m.hip_breadth / m.stature, 0.10, 0.02 * spread);
  EXPECT_NEAR(m.head_height / m.stature, 0.14, 0.02 * spread);  // neck joint to vertex
  EXPECT_NEAR(m.arm_length / m.stature, 0.30, 0.03 * spread);   // shoulder to wrist
}

TEST(BuiltinBody, HumanProportionsAtTheMeanAndExtremes) {
  Measures mean = measure({});
  EXPECT_GT(mean.stature, 1.65);
  EXPECT_LT(mean.stature, 1.80);
  expectHumanProportions(mean, "mean");
  for (int s = 0; s < 12; ++s) {
    for (double v : {-3.0, 3.0}) {
      std::vector<double> betas(12, 0.0);
      betas[s] = v;
      expectHumanProportions(measure(betas),
                             builtinShapeParameters()[s].name + std::string(v > 0 ? " +3" : " -3"),
                             1.6);
    }
  }
  // Stature, leg and torso length together span adults from about 1.50 to 2.00 m.
  std::vector<double> small(12, 0.0), tall(12, 0.0);
  small[0] = small[5] = small[6] = -3;
  tall[0] = tall[5] = tall[6] = 3;
  EXPECT_LT(measure(small).stature, 1.52);
  EXPECT_GT(measure(tall).stature, 1.98);
}

TEST(BuiltinBody, EachShapeParameterDoesWhatItsNameSays) {
  Measures m0 = measure({});
  auto with = [](int s, double v) {
    std::vector<double> b(12, 0.0);
    b[s] = v;
    return measure(b);
  };
  EXPECT_NEAR(with(0, 1).stature - m0.stature, 0.045 * m0.stature, 0.01);
  EXPECT_GT(with(2, 1).shoulder_breadth, m0.shoulder_breadth + 0.015);
  EXPECT_GT(with(3, 1).hip_breadth, m0.hip_breadth + 0.012);
  EXPECT_GT(with(4, 1).arm_length, m0.arm_length * 1.03);
  EXPECT_GT(with(5, 1).hip_height, m0.hip_height * 1.03);
  EXPECT_GT(with(6, 1).stature, m0.stature + 0.015);
  EXPECT_GT(with(7, 1).head_height, m0.head_height * 1.03);
  for (const auto& p : builtinShapeParameters()) EXPECT_GT(std::string(p.meaning).size(), 5u);
}

TEST(BuiltinBody, MarkersLandWhereTheirNamesSay) {
  const BodyModel& model = test::builtinBody();
  // Same names and order as the SMPL-X layouts (CMU-41 alphabetical, SSM2-67 MOJO's order).
  for (const auto& [mine, ref] :
       {std::make_pair(&test::builtinLayout("CMU41"), "smplx_CMU41"),
        std::make_pair(&test::builtinLayout("SSM2_67"), "smplx_SSM2_67")}) {
    auto theirs = loadMarkerLayout(test::assetPath(std::string("markers/") + ref + ".json"));
    ASSERT_TRUE(theirs.ok());
    EXPECT_EQ(mine->names, theirs->names) << ref;
    EXPECT_TRUE(mine->validateFor(model).ok());
    auto bad = anatomyViolations(*mine, posedMesh(model.restPose()));
    std::string all;
    for (const auto& b : bad) all += " " + b;
    EXPECT_TRUE(bad.empty()) << mine->name << ":" << all;
  }
}

TEST(BuiltinBody, MarkersRelativeToTheJoints) {
  const BodyModel& model = test::builtinBody();
  auto rest = model.evaluate(model.restPose());
  const auto& v = rest->vertices;
  const auto& j = rest->joints;
  const MarkerLayout& l = test::builtinLayout("SSM2_67");
  auto at = [&](const char* name) { return v[l.vertex_ids[l.find(name)]]; };
  for (const char* head : {"LFHD", "RFHD", "LBHD", "RBHD"})
    EXPECT_GT(at(head).y(), j[joint("neck")].y()) << head;
  EXPECT_LT(at("LHEE").z(), j[joint("left_ankle")].z());
  EXPECT_GT(at("LTOE").z(), j[joint("left_foot")].z());
  EXPECT_GT(at("LELB").x(), j[joint("left_shoulder")].x());
  EXPECT_LT(at("C7").z(), j[joint("neck")].z());
  EXPECT_GT(at("LKNE").x(), j[joint("left_knee")].x());  // lateral knee, outside the joint
  EXPECT_LT(at("LKNI").x(), j[joint("left_knee")].x());  // medial knee, inside
}

TEST(BuiltinBody, SkinningBendsElbowsAndKneesWithoutCollapse) {
  const BodyModel& model = test::builtinBody();
  for (int v = 0; v < model.numVertices(); ++v) {
    double sum = 0;
    int nonzero = 0;
    for (int j = 0; j < model.numJoints(); ++j) {
      double w = model.arrays().weights[static_cast<std::size_t>(v) * model.numJoints() + j];
      sum += w;
      nonzero += w > 0;
    }
    ASSERT_NEAR(sum, 1.0, 1e-9);
    ASSERT_LE(nonzero, 4);
  }
  const auto rest = model.evaluate(model.restPose());
  for (const auto& [name, aa] : {std::make_pair("left_elbow", Eigen::Vector3d(0, -kPi / 2, 0)),
                                 std::make_pair("right_knee", Eigen::Vector3d(kPi / 2, 0, 0))}) {
    BodyPose pose = model.restPose();
    const int j = joint(name);
    for (int k = 0; k < 3; ++k) pose.axis_angles[3 * j + k] = aa[k];
    auto bent = model.evaluate(pose);
    const Eigen::Vector3d c = rest->joints[j];
    // Vertices around the joint keep their distance from it (no collapse, no candy wrapper).
    double ratio_sum = 0, worst = 1e9;
    int n = 0;
    for (int v = 0; v < model.numVertices(); ++v) {
      double d0 = (rest->vertices[v] - c).norm();
      if (d0 > 0.07) continue;
      double d1 = (bent->vertices[v] - bent->joints[j]).norm();
      ratio_sum += d1 / d0, worst = std::min(worst, d1 / d0), ++n;
    }
    ASSERT_GT(n, 50) << name;
    EXPECT_GT(ratio_sum / n, 0.85) << name;
    EXPECT_GT(worst, 0.35) << name;
  }
}

TEST(BuiltinBody, RegressorReproducesTheJointsAndFollowsTheShape) {
  const BodyModel& model = test::builtinBody();
  auto rest = model.restJoints({});
  EXPECT_NEAR(rest[joint("pelvis")].y(), 0.935, 1e-9);
  EXPECT_NEAR(rest[joint("left_wrist")].x(), 0.69, 1e-9);
  std::vector<double> taller(12, 0.0);
  taller[0] = 1;
  auto t = model.restJoints(taller);
  EXPECT_NEAR(t[joint("head")].y(), rest[joint("head")].y() * 1.045, 0.01);
  // Left joints at +X (body left), right at -X, as in SMPL.
  EXPECT_GT(rest[joint("left_hip")].x(), 0);
  EXPECT_LT(rest[joint("right_shoulder")].x(), 0);
}

TEST(BuiltinBody, DeterministicAndMatchesTheAsset) {
  const BodyModel& model = test::builtinBody();
  auto built = buildBuiltinBody();
  ASSERT_TRUE(built.ok()) << built.error().message();
  const BodyModelArrays& a = built->arrays;
  const BodyModelArrays& b = model.arrays();
  ASSERT_EQ(a.v_template.size(), b.v_template.size());
  EXPECT_EQ(a.faces, b.faces);
  auto maxDiff = [](const std::vector<double>& x, const std::vector<double>& y) {
    double d = x.size() == y.size() ? 0.0 : 1e9;
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
      d = std::max(d, std::abs(x[i] - y[i]));
    return d;
  };
  // Bit-identical from the same build; 1e-9 allows other compiler flags (sanitizer builds).
  EXPECT_LT(maxDiff(a.v_template, b.v_template), 1e-9);
  EXPECT_LT(maxDiff(a.shapedirs, b.shapedirs), 1e-9);
  EXPECT_LT(maxDiff(a.weights, b.weights), 1e-9);
  EXPECT_LT(maxDiff(a.j_regressor, b.j_regressor), 1e-9);
  EXPECT_EQ(built->cmu41.vertex_ids, test::builtinLayout("CMU41").vertex_ids);
  EXPECT_EQ(built->ssm2_67.vertex_ids, test::builtinLayout("SSM2_67").vertex_ids);
  EXPECT_EQ(model.kind(), BodyKind::kBuiltin);
  EXPECT_EQ(model.arrays().joint_names, builtinJointNames());
  test::TempDir dir;
  ASSERT_TRUE(saveBodyModel(model, dir.file("b.npz"), true).ok());
  auto loaded = loadBodyModel(dir.file("b.npz"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_EQ(loaded->arrays().v_template, b.v_template);
}

TEST(BuiltinBody, InvalidOptions) {
  BuiltinBodyOptions o;
  o.grid = 0.001;
  EXPECT_FALSE(buildBuiltinBody(o).ok());
  o = BuiltinBodyOptions();
  o.smoothing_iterations = -1;
  EXPECT_FALSE(o.validate().ok());
}

}  // namespace
}  // namespace mojo::engine
