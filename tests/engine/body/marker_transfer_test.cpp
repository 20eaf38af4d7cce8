// Marker transfer by alignment, on the shipped built-in body: a layout moved from the body's own
// rest mesh (moved, turned a little and scaled) comes back as the same vertex ids.
#include "engine/body/marker_transfer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "tests/test_assets.h"

namespace mojo::engine {
namespace {

// Source = the body's own rest mesh, scaled by `scale`, turned by `yaw` about +Y and moved.
void expectSameMarkers(double scale, double yaw, int max_different, double max_distance) {
  const BodyModel& model = test::builtinBody();
  const MarkerLayout& layout = test::builtinLayout("CMU41");
  auto rest = model.evaluate(model.restPose());
  ASSERT_TRUE(rest.ok());
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std::vector<Eigen::Vector3d> src;
  for (const auto& v : rest->vertices)
    src.push_back(scale * (R * v) + Eigen::Vector3d(0.3, 0.1, -0.2));
  auto moved = transferMarkers(src, layout, model);
  ASSERT_TRUE(moved.ok()) << moved.error().message();
  int different = 0;
  for (int m = 0; m < layout.size(); ++m) {
    different += moved->layout.vertex_ids[m] != layout.vertex_ids[m];
    const double d =
        (rest->vertices[moved->layout.vertex_ids[m]] - rest->vertices[layout.vertex_ids[m]]).norm();
    EXPECT_LT(d, max_distance) << layout.names[m];
    EXPECT_LT(moved->residuals[m], 0.01) << layout.names[m];
  }
  EXPECT_LE(different, max_different);
  EXPECT_EQ(moved->layout.names, layout.names);
}

TEST(MarkerTransfer, OwnRestMeshScaledAndMovedGivesTheSameMarkers) {
  // The arms are posed onto lines fitted to the source's arm surface, a degree or two off the
  // bones: a few markers move to a neighbouring vertex (13 mm spacing).
  expectSameMarkers(1.08, 0.0, 4, 0.015);
}

TEST(MarkerTransfer, OwnRestMeshTurnedGivesNearbyMarkers) {
  // A turned source also turns its arm lines, so the target's arms are posed a little
  // differently from the source's: markers land on neighbouring vertices at most.
  expectSameMarkers(0.95, 0.05, 15, 0.03);
}

TEST(MarkerTransfer, RefusesBadInput) {
  const BodyModel& model = test::builtinBody();
  const MarkerLayout& layout = test::builtinLayout("CMU41");
  std::vector<Eigen::Vector3d> tiny(50, Eigen::Vector3d::Zero());
  EXPECT_FALSE(transferMarkers(tiny, layout, model).ok());
  MarkerTransferOptions o;
  o.icp_trim = 0.95;
  EXPECT_FALSE(o.validate().ok());
}

}  // namespace
}  // namespace mojo::engine
