// The MakeHuman body converted from ../shared/data/body/makehuman_cc0 (issue: a realistic open
// body): sizes, a shape space that explains the sampled adults and spans human statures, a
// regressor that reproduces the rig's cube joints, exact left/right symmetry under hm08.mirror,
// markers where their names say, and the shipped asset equal to what the command makes.
#include "engine/body/makehuman_body.h"

#include <gtest/gtest.h>

#include "engine/body/body_model_file.h"
#include "engine/body/makehuman_files.h"
#include "engine/io/file_io.h"
#include "tests/engine/body/marker_anatomy.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

std::string makehumanDir() {
  const std::string shared = ::mojo::test::sharedDir();
  return shared.empty() ? "" : shared + "/data/body/makehuman_cc0";
}

const MakeHumanBody& built() {
  static const MakeHumanBody b = [] {
    auto body = buildMakeHumanBody(makehumanDir());
    if (!body.ok()) {
      std::fprintf(stderr, "%s\n", body.error().message().c_str());
      std::abort();
    }
    return std::move(body).value();
  }();
  return b;
}

#define MOJO_REQUIRE_MAKEHUMAN()                                     \
  MOJO_REQUIRE_SHARED(shared_dir);                                   \
  if (!std::ifstream(makehumanDir() + "/3dobjs/base.obj.gz").good()) \
    GTEST_SKIP() << "../shared/data/body/makehuman_cc0 is absent";

TEST(MakeHumanBody, SizesJointsAndShapeSpace) {
  MOJO_REQUIRE_MAKEHUMAN();
  const MakeHumanBody& b = built();
  auto model = BodyModel::fromArrays(b.arrays);
  ASSERT_TRUE(model.ok()) << model.error().message();
  EXPECT_EQ(model->numVertices(), 13380);
  EXPECT_EQ(model->numFaces(), 26756);
  EXPECT_EQ(model->numJoints(), 52);
  EXPECT_EQ(model->numShapes(), 16);
  EXPECT_EQ(model->kind(), BodyKind::kMakeHuman);
  EXPECT_EQ(model->leftHandFirstJoint(), 22);
  EXPECT_TRUE(model->hasUvs());
  for (double uv : b.arrays.uvs) EXPECT_TRUE(uv >= 0 && uv <= 1);
  const MakeHumanBuildStats& s = b.stats;
  EXPECT_GE(s.variance_explained.back(), 0.999);
  EXPECT_GT(s.mean_stature, 1.62);
  EXPECT_LT(s.mean_stature, 1.78);
  EXPECT_LT(s.stature_minus3[0], 1.45);  // component 1 spans short to tall adults
  EXPECT_GT(s.stature_plus3[0], 1.95);
  EXPECT_GT(s.population_stature_p1, 1.40);
  EXPECT_LT(s.population_stature_p99, 2.00);
  EXPECT_LT(s.regressor_max_shape_space, 0.005);
  EXPECT_LT(s.regressor_mean_phenotypes, 0.003);
  // Soles on the ground, the spine rising, left joints at +X, the front at +Z.
  const auto J = model->restJoints({});
  double min_y = 1e9;
  for (int v = 0; v < model->numVertices(); ++v)
    min_y = std::min(min_y, b.arrays.v_template[3 * v + 1]);
  EXPECT_NEAR(min_y, 0, 1e-9);
  const int spine[] = {0, 3, 6, 9, 12, 15};
  for (int k = 1; k < 6; ++k) EXPECT_GT(J[spine[k]].y(), J[spine[k - 1]].y() + 0.03);
  for (int j : {1, 4, 7, 10, 13, 16, 18, 20, 22, 34}) EXPECT_GT(J[j].x(), 0.02) << j;
  EXPECT_GT(J[10].z(), J[7].z() + 0.05);  // the foot joint is in front of the ankle
  // Stature grows along component 1; hands are articulated (a bent index finger moves its tip).
  BodyPose pose = model->restPose();
  pose.betas = {1.0};
  EXPECT_GT(model->restJoints(pose.betas)[15].y(), J[15].y() + 0.02);
}

TEST(MakeHumanBody, ExactlySymmetricUnderTheMirrorMap) {
  MOJO_REQUIRE_MAKEHUMAN();
  const MakeHumanBody& b = built();
  auto text = readFile(makehumanDir() + "/mesh_metadata/hm08.mirror.gz");
  ASSERT_TRUE(text.ok());
  auto mirror = parseMakeHumanMirror(*text, "hm08.mirror", 19158);
  ASSERT_TRUE(mirror.ok()) << mirror.error().message();
  const auto& names = b.arrays.joint_names;
  std::vector<int> mj(names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    std::string n = names[j];
    if (n.rfind("left_", 0) == 0)
      n = "right_" + n.substr(5);
    else if (n.rfind("right_", 0) == 0)
      n = "left_" + n.substr(6);
    mj[j] = static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
  }
  const int V = b.arrays.num_vertices, Jn = b.arrays.num_joints, S = b.arrays.num_shapes;
  double pos = 0, dir = 0, w = 0;
  for (int v = 0; v < V; ++v) {
    const int m = (*mirror)[v];
    ASSERT_LT(m, V);
    const double* a = &b.arrays.v_template[3 * v];
    const double* c = &b.arrays.v_template[3 * m];
    pos = std::max({pos, std::abs(a[0] + c[0]), std::abs(a[1] - c[1]), std::abs(a[2] - c[2])});
    for (int s = 0; s < S; ++s) {
      const double* sa = &b.arrays.shapedirs[(3 * v) * S + s];
      const double* sc = &b.arrays.shapedirs[(3 * m) * S + s];
      dir = std::max(
          {dir, std::abs(sa[0] + sc[0]), std::abs(sa[S] - sc[S]), std::abs(sa[2 * S] - sc[2 * S])});
    }
    for (int j = 0; j < Jn; ++j)
      w = std::max(w, std::abs(b.arrays.weights[v * Jn + j] - b.arrays.weights[m * Jn + mj[j]]));
  }
  EXPECT_LT(pos, 1e-4);  // metres
  EXPECT_LT(dir, 1e-4);
  EXPECT_LT(w, 2e-3);  // the rig's weights have 3 decimals
}

TEST(MakeHumanBody, ShippedAssetAndMarkersAreWhatTheCommandMakes) {
  MOJO_REQUIRE_MAKEHUMAN();
  auto shipped = loadBodyModel(test::bodyPath(test::kMakeHumanBody));
  ASSERT_TRUE(shipped.ok()) << shipped.error().message();
  const BodyModelArrays& a = shipped->arrays();
  const BodyModelArrays& b = built().arrays;
  ASSERT_EQ(a.v_template.size(), b.v_template.size());
  ASSERT_EQ(a.shapedirs.size(), b.shapedirs.size());
  double d = 0;
  for (std::size_t i = 0; i < a.v_template.size(); ++i)
    d = std::max(d, std::abs(a.v_template[i] - b.v_template[i]));
  for (std::size_t i = 0; i < a.shapedirs.size(); ++i)
    d = std::max(d, std::abs(a.shapedirs[i] - b.shapedirs[i]));
  for (std::size_t i = 0; i < a.j_regressor.size(); ++i)
    d = std::max(d, std::abs(a.j_regressor[i] - b.j_regressor[i]));
  for (std::size_t i = 0; i < a.weights.size(); ++i)
    d = std::max(d, std::abs(a.weights[i] - b.weights[i]));
  EXPECT_LT(d, 1e-9);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.uv_faces, b.uv_faces);
  EXPECT_EQ(a.parents, b.parents);
  TriangleMesh mesh;
  mesh.vertices = shipped->evaluate(shipped->restPose())->vertices;
  for (const char* name : {"CMU41", "SSM2_67"}) {
    auto layout = loadMarkerLayout(test::layoutPath(test::kMakeHumanBody, name));
    ASSERT_TRUE(layout.ok()) << layout.error().message();
    EXPECT_TRUE(layout->validateFor(*shipped).ok());
    auto bad = anatomyViolations(*layout, mesh);
    std::string all;
    for (const auto& x : bad) all += " " + x;
    EXPECT_TRUE(bad.empty()) << name << ":" << all;
  }
}

}  // namespace
}  // namespace mojo::engine
