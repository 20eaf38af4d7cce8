// faceForward: the reference body faces +Z above the origin afterwards, and every frame's body
// equals the original body moved by one rigid motion about the vertical (vertices computed by
// BodyModel::evaluate before and after, the motion applied by hand).
#include "engine/export/face_forward.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/test_assets.h"

namespace mojo::engine {
namespace {

BodyPose randomPose(std::mt19937* rng, double heading) {
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  BodyPose p = test::builtinBody().restPose();
  p.betas.assign(test::builtinBody().numShapes(), 0.0);
  p.betas[0] = 0.7;
  for (double& a : p.axis_angles) a = u(*rng);
  // A global orientation with the given heading, plus some tilt.
  setJointRotation(
      &p, 0,
      Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix() *
          Eigen::AngleAxisd(u(*rng) * 0.5, Eigen::Vector3d::UnitX()).toRotationMatrix());
  p.translation = Eigen::Vector3d(3 * u(*rng), 0.1 * u(*rng), 3 * u(*rng));
  return p;
}

TEST(FaceForward, ReferenceFacesPlusZAboveTheOriginAndEveryFrameMovesRigidly) {
  std::mt19937 rng(3);
  for (double heading : {0.0, 1.2, -2.5, 3.1}) {
    GltfMotion motion;
    for (int f = 0; f < 3; ++f) motion.history.push_back(randomPose(&rng, heading + 0.1 * f));
    for (int k = 0; k < 2; ++k)
      motion.samples.push_back({randomPose(&rng, heading - 1), randomPose(&rng, heading + 2)});
    const GltfMotion before = motion;
    ASSERT_TRUE(faceForward(test::builtinBody(), &motion).ok());

    // The reference (last observed) body: forward along +Z, pelvis at x = z = 0, same height.
    const auto ref_before = *test::builtinBody().evaluate(before.history.back());
    const auto ref_after = *test::builtinBody().evaluate(motion.history.back());
    const Eigen::Vector3d fwd = jointRotation(motion.history.back(), 0) * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(fwd.x(), 0, 1e-9);
    EXPECT_GT(fwd.z(), 0);
    EXPECT_NEAR(ref_after.joints[0].x(), 0, 1e-9);
    EXPECT_NEAR(ref_after.joints[0].z(), 0, 1e-9);
    EXPECT_NEAR(ref_after.joints[0].y(), ref_before.joints[0].y(), 1e-9);

    // One rigid motion for all frames: v' = R (v - pivot) + (0, pivot.y, 0), R about +Y by the
    // angle that takes the reference's horizontal forward to +Z.
    const Eigen::Vector3d f0 = jointRotation(before.history.back(), 0) * Eigen::Vector3d::UnitZ();
    const double angle = std::atan2(f0.x(), f0.z());
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(-angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d pivot = ref_before.joints[0];
    auto expectMoved = [&](const BodyPose& a, const BodyPose& b) {
      const auto va = *test::builtinBody().evaluate(a), vb = *test::builtinBody().evaluate(b);
      double worst = 0;
      for (std::size_t v = 0; v < va.vertices.size(); ++v) {
        const Eigen::Vector3d want =
            R * (va.vertices[v] - pivot) + Eigen::Vector3d(0, pivot.y(), 0);
        worst = std::max(worst, (vb.vertices[v] - want).norm());
      }
      EXPECT_LT(worst, 1e-9) << "heading " << heading;
    };
    for (std::size_t f = 0; f < motion.history.size(); ++f)
      expectMoved(before.history[f], motion.history[f]);
    for (std::size_t k = 0; k < motion.samples.size(); ++k)
      for (std::size_t f = 0; f < motion.samples[k].size(); ++f)
        expectMoved(before.samples[k][f], motion.samples[k][f]);
  }
}

TEST(FaceForward, RefusesAnEmptyMotionAndWrongPoseSizes) {
  GltfMotion empty;
  EXPECT_FALSE(faceForward(test::builtinBody(), &empty).ok());
  GltfMotion bad;
  bad.history.push_back(test::builtinBody().restPose());
  bad.history[0].axis_angles.resize(6);
  const auto st = faceForward(test::builtinBody(), &bad);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message().find("expected"), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
