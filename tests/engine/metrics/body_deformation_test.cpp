#include "engine/metrics/body_deformation.h"

#include <gtest/gtest.h>

namespace mojo::engine {
namespace {

const std::vector<std::string> kNames = {"RFHD", "LFHD", "RBHD", "LBHD", "RSHO", "LSHO",
                                         "CLAV", "C7",   "RFWT", "LFWT", "LBWT", "RBWT"};

TEST(BodyDeformation, RigidMotionHasNone) {
  auto groups = deformationGroups(kNames);
  ASSERT_TRUE(groups.ok());
  std::vector<std::vector<Eigen::Vector3d>> frames;
  for (int t = 0; t < 10; ++t) {
    std::vector<Eigen::Vector3d> f;
    for (int m = 0; m < 12; ++m) f.emplace_back(m * 0.1 + t, std::sin(m), 0.2 * m);
    frames.push_back(f);
  }
  auto d = bodyDeformation(frames, *groups);
  EXPECT_NEAR(d.head, 0, 1e-12);
  EXPECT_NEAR(d.upper_torso, 0, 1e-12);
  EXPECT_NEAR(d.lower_torso, 0, 1e-12);
}

TEST(BodyDeformation, HandComputedCase) {
  // Head markers on a line; LFHD alternates between x = 1 and x = 3 (RFHD at 0, others far):
  // pair (RFHD, LFHD) distances 1, 3 -> std 1; (LFHD, RBHD) with RBHD at 10: 9, 7 -> std 1;
  // (LFHD, LBHD) with LBHD at 20: 19, 17 -> 1. Pairs without LFHD are constant. Sum = 3.
  auto groups = deformationGroups(kNames);
  ASSERT_TRUE(groups.ok());
  std::vector<std::vector<Eigen::Vector3d>> frames(2, std::vector<Eigen::Vector3d>(12));
  for (int t = 0; t < 2; ++t) {
    for (int m = 0; m < 12; ++m) frames[t][m] = Eigen::Vector3d(5 * m, 100, 0);
    frames[t][0] = Eigen::Vector3d(0, 0, 0);
    frames[t][1] = Eigen::Vector3d(t == 0 ? 1 : 3, 0, 0);
    frames[t][2] = Eigen::Vector3d(10, 0, 0);
    frames[t][3] = Eigen::Vector3d(20, 0, 0);
  }
  auto d = bodyDeformation(frames, *groups);
  EXPECT_NEAR(d.head, 3.0, 1e-12);
  EXPECT_NEAR(d.upper_torso, 0, 1e-12);
}

TEST(BodyDeformation, MissingMarkerIsNamed) {
  auto g = deformationGroups({"RFHD", "LFHD"});
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message().find("RBHD"), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
