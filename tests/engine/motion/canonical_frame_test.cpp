#include "engine/motion/canonical_frame.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace mojo::engine {
namespace {

TEST(CanonicalFrame, PelvisAtTheOriginFacingPlusY) {
  // A body facing world -x: its right hip is at world +y... rotated by 30 degrees of yaw.
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d pelvis(2, -1, 0.95);
  const Eigen::Vector3d left = pelvis + yaw * Eigen::Vector3d(-0.1, 0, -0.05);
  const Eigen::Vector3d right = pelvis + yaw * Eigen::Vector3d(0.1, 0.0, -0.08);  // tilted hips
  auto f = canonicalFrameFromHips(pelvis, left, right, 0.02);
  ASSERT_TRUE(f.ok());
  const Eigen::Vector3d p = f->toCanonical(pelvis);
  EXPECT_NEAR(p.x(), 0, 1e-12);
  EXPECT_NEAR(p.y(), 0, 1e-12);
  EXPECT_NEAR(p.z(), 0.93, 1e-12);  // height above the ground at z = 0.02
  const Eigen::Vector3d r = f->toCanonical(right) - f->toCanonical(left);
  EXPECT_GT(r.x(), 0.19);
  EXPECT_NEAR(r.y(), 0, 1e-12);  // the horizontal hip line is the x axis
  // Forward (the yawed +y) is canonical +y; up stays up.
  EXPECT_NEAR((f->rotation * (yaw * Eigen::Vector3d::UnitY())).y(), 1, 1e-12);
  EXPECT_NEAR((f->rotation * Eigen::Vector3d::UnitZ()).z(), 1, 1e-12);
  EXPECT_NEAR(f->rotation.determinant(), 1, 1e-12);
  const Eigen::Vector3d q(0.3, -2, 1);
  EXPECT_LT((f->toWorld(f->toCanonical(q)) - q).norm(), 1e-12);
}

TEST(CanonicalFrame, DegenerateHipsAreRefused) {
  const Eigen::Vector3d p(0, 0, 1);
  EXPECT_FALSE(canonicalFrameFromHips(p, p + Eigen::Vector3d(0, 0, 0.1), p).ok());
  EXPECT_FALSE(canonicalFrameFromHips(p, p, Eigen::Vector3d(NAN, 0, 0)).ok());
}

TEST(CanonicalFrame, YUpToZUpKeepsHandedness) {
  const Eigen::Matrix3d m = yUpToZUp();
  EXPECT_NEAR(m.determinant(), 1, 1e-12);
  EXPECT_LT((m * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

}  // namespace
}  // namespace mojo::engine
