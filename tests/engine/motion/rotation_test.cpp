#include "engine/motion/rotation.h"

#include <gtest/gtest.h>

#include <random>

namespace mojo::engine {
namespace {

TEST(Rotation, EulerRoundTripForAllOrders) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> a(-kPi, kPi), b(-kPi / 2 + 0.01, kPi / 2 - 0.01);
  for (AxisOrder order :
       std::vector<AxisOrder>{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}) {
    for (int i = 0; i < 200; ++i) {
      double angles[3] = {a(rng), b(rng), a(rng)};
      Eigen::Quaterniond q = eulerToQuaternion(order, angles);
      auto back = quaternionToEuler(order, q);
      EXPECT_NEAR(back[0], angles[0], 1e-9) << axisOrderName(order);
      EXPECT_NEAR(back[1], angles[1], 1e-9);
      EXPECT_NEAR(back[2], angles[2], 1e-9);
    }
  }
}

TEST(Rotation, GimbalLockStillReproducesTheRotation) {
  AxisOrder order = {2, 1, 0};
  double angles[3] = {0.3, kPi / 2, -0.4};
  Eigen::Quaterniond q = eulerToQuaternion(order, angles);
  auto back = quaternionToEuler(order, q);
  Eigen::Quaterniond q2 = eulerToQuaternion(order, back.data());
  EXPECT_LT(rotationAngle(q.inverse() * q2), 1e-7);
}

TEST(Rotation, BvhConventionFirstChannelOutermost) {
  // "Zrotation Xrotation": R = Rz(90) * Rx(90) maps +Y to +X... check by columns.
  double angles[2] = {kPi / 2, kPi / 2};
  Eigen::Matrix3d r = eulerToQuaternion({2, 0}, angles).toRotationMatrix();
  Eigen::Matrix3d expected = (Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()))
                                 .toRotationMatrix();
  EXPECT_LT((r - expected).norm(), 1e-12);
}

TEST(Rotation, AxisAngle) {
  Eigen::Vector3d aa(0.1, -0.7, 0.3);
  EXPECT_LT((quaternionToAxisAngle(axisAngleToQuaternion(aa)) - aa).norm(), 1e-12);
  EXPECT_LT(quaternionToAxisAngle(Eigen::Quaterniond::Identity()).norm(), 1e-15);
  EXPECT_NEAR(rotationAngle(axisAngleToQuaternion(aa)), aa.norm(), 1e-12);
}

}  // namespace
}  // namespace mojo::engine
