#include "engine/util/point_frames.h"

#include <gtest/gtest.h>

namespace mojo::engine {
namespace {

TEST(PointFrames, FlatArraysToFramesOfPoints) {
  // T = 2 frames of N = 2 points: (1, 2, 3), (4, 5, 6); (7, 8, 9), (10, 11, 12).
  const std::vector<float> v = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const auto frames = pointFrames(v.data(), 2, 2);
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_EQ(frames[1].size(), 2u);
  EXPECT_EQ(frames[1][0], Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(frames[0][1], Eigen::Vector3d(4, 5, 6));
  // Rotated: (x, y, z) -> (x, z, -y), canonical Z up to the body's Y up.
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const auto turned = pointFrame(v.data() + 3, 1, r);
  EXPECT_EQ(turned[0], Eigen::Vector3d(4, 6, -5));
}

}  // namespace
}  // namespace mojo::engine
