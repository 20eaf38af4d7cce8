// The shipped SMPL-X and SMPL marker layouts (assets/markers) on the CC BY rest meshes of
// ../shared/reference/smpl-template-meshes (same vertex order as the models): every marker lands
// on the side and body part its name says. Model frame: Y up, +Z forward, +X = body left.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "engine/body/marker_layout.h"
#include "engine/export/obj_mesh.h"
#include "tests/engine/body/marker_anatomy.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

struct Case {
  const char* layout;
  const char* mesh;
  int markers;
};

TEST(SharedMarkerLayouts, LandWhereTheirNamesSay) {
  MOJO_REQUIRE_SHARED(shared);
  const Case cases[] = {
      {"smplx_CMU41", "human_neutral", 41}, {"smplx_SSM2_67", "human_neutral", 67},
      {"smpl_CMU41", "human_man", 41},      {"smpl_SSM2_67", "human_man", 67},
      {"smpl_CMU41", "human_woman", 41},    {"smpl_SSM2_67", "human_woman", 67}};
  for (const Case& c : cases) {
    auto layout = loadMarkerLayout(test::assetPath("markers/" + std::string(c.layout) + ".json"));
    ASSERT_TRUE(layout.ok()) << layout.error().message();
    EXPECT_EQ(layout->size(), c.markers);
    auto mesh = readObj(shared + "/reference/smpl-template-meshes/" + c.mesh + ".obj");
    ASSERT_TRUE(mesh.ok()) << mesh.error().message();
    auto bad = anatomyViolations(*layout, *mesh);
    std::string all;
    for (const auto& b : bad) all += " " + b;
    EXPECT_TRUE(bad.empty()) << c.layout << " on " << c.mesh << ":" << all;
  }
}

TEST(SharedMarkerLayouts, MirroredLayoutIsCaught) {
  MOJO_REQUIRE_SHARED(shared);
  auto layout = loadMarkerLayout(test::assetPath("markers/smplx_CMU41.json"));
  auto mesh = readObj(shared + "/reference/smpl-template-meshes/human_neutral.obj");
  ASSERT_TRUE(layout.ok() && mesh.ok());
  std::swap(layout->vertex_ids[layout->find("LHEE")], layout->vertex_ids[layout->find("RHEE")]);
  auto bad = anatomyViolations(*layout, *mesh);
  EXPECT_GE(bad.size(), 2u);  // both heels are on the wrong side
  EXPECT_NE(std::find(bad.begin(), bad.end(), "LHEE"), bad.end());
}

}  // namespace
}  // namespace mojo::engine
