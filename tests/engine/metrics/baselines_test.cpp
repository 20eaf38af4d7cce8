// The trivial baselines against futures computed by hand, and the travel statistics.
#include "engine/metrics/baselines.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mojo::engine {
namespace {

// Two points walking +y at 0.1 m per frame for 6 frames: (0, 0.1 t, 1) and (1, 0.1 t, 0.5), with
// the second point's z rising 0.01 per frame.
std::vector<float> walkingHistory() {
  std::vector<float> h;
  for (int t = 0; t < 6; ++t) {
    const float y = 0.1f * t;
    h.insert(h.end(), {0.f, y, 1.f, 1.f, y, 0.5f + 0.01f * t});
  }
  return h;
}

TEST(Baselines, ZeroAndConstantVelocityByHand) {
  auto z = predictBaseline("zero_velocity", walkingHistory(), 6, 6, 3, 15);
  ASSERT_TRUE(z.ok()) << z.error().message();
  ASSERT_EQ(z->samples, 1);
  ASSERT_EQ(z->futures.size(), 3u * 6);
  for (int t = 0; t < 3; ++t) {
    EXPECT_FLOAT_EQ(z->futures[t * 6 + 1], 0.5f);
    EXPECT_FLOAT_EQ(z->futures[t * 6 + 5], 0.55f);
  }
  auto c = predictBaseline("constant_velocity", walkingHistory(), 6, 6, 3, 15);
  ASSERT_TRUE(c.ok());
  for (int t = 0; t < 3; ++t) {
    EXPECT_NEAR(c->futures[t * 6 + 1], 0.5 + 0.1 * (t + 1), 1e-6);
    EXPECT_NEAR(c->futures[t * 6 + 5], 0.55 + 0.01 * (t + 1), 1e-6);  // z continues too
    EXPECT_NEAR(c->futures[t * 6 + 0], 0.0, 1e-6);
  }
}

TEST(Baselines, RigidVelocityKeepsHeightsAndMovesTheCentroid) {
  auto r = predictBaseline("rigid_velocity", walkingHistory(), 6, 6, 4, 15);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->samples, 1);
  for (int t = 0; t < 4; ++t) {
    EXPECT_NEAR(r->futures[t * 6 + 1], 0.5 + 0.1 * (t + 1), 1e-6);
    EXPECT_NEAR(r->futures[t * 6 + 5], 0.55, 1e-6);  // heights held, unlike constant velocity
  }
}

TEST(Baselines, FiftyRigidTranslations) {
  auto r = predictBaseline("rigid_translations", walkingHistory(), 6, 6, 15, 15);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->samples, 50);
  // Sample 0: heading 0 (+y) at 0.25 m/s; after 15 frames at 15 fps, 0.25 m further.
  EXPECT_NEAR(r->futures[14 * 6 + 1], 0.75, 1e-5);
  EXPECT_NEAR(r->futures[14 * 6 + 0], 0.0, 1e-5);
  // Sample 6: heading 0 at 3 m/s.
  EXPECT_NEAR(r->futures[(6 * 15 + 14) * 6 + 1], 3.5, 1e-5);
  // Sample 7 + 6 = 13: +45 degrees (towards -x) at 3 m/s.
  EXPECT_NEAR(r->futures[(13 * 15 + 14) * 6 + 0], -3 / std::sqrt(2.0), 1e-5);
  // The last sample stands still.
  EXPECT_NEAR(r->futures[(49 * 15 + 14) * 6 + 1], 0.5, 1e-6);
}

TEST(Baselines, BadInputIsRefused) {
  EXPECT_FALSE(predictBaseline("oracle", walkingHistory(), 6, 6, 3, 15).ok());
  EXPECT_FALSE(predictBaseline("zero_velocity", walkingHistory(), 6, 5, 3, 15).ok());
  EXPECT_FALSE(predictBaseline("zero_velocity", walkingHistory(), 5, 6, 3, 15).ok());
  auto h = walkingHistory();
  h[3] = NAN;
  EXPECT_FALSE(predictBaseline("zero_velocity", h, 6, 6, 3, 15).ok());
  const auto full = walkingHistory();
  const std::vector<float> short_h(full.begin(), full.begin() + 24);
  EXPECT_FALSE(predictBaseline("rigid_velocity", short_h, 4, 6, 3, 15).ok());
}

TEST(Baselines, TravelStatistics) {
  const float from[6] = {0, 0, 1, 2, 0, 0};  // centroid (1, 0)
  const float to[6] = {3, 4, 0, 5, 4, 9};    // centroid (4, 4): 5 m, heights ignored
  EXPECT_NEAR(horizontalTravel(from, to, 6), 5.0, 1e-9);
  // gt ends at (4, 4); three samples end 1, 2 and 3 m along x from the start.
  const float gt[12] = {0, 0, 0, 2, 0, 0, 3, 4, 0, 5, 4, 0};
  std::vector<float> pred;
  for (int k = 1; k <= 3; ++k) {
    const float x = static_cast<float>(k);
    pred.insert(pred.end(), {0, 0, 0, 2, 0, 0, x, 0, 0, 2 + x, 0, 0});
  }
  auto s = futureTravel(from, gt, pred.data(), 3, 2, 6);
  EXPECT_NEAR(s.recorded, 5.0, 1e-9);
  EXPECT_NEAR(s.median, 2.0, 1e-6);
  EXPECT_NEAR(s.p25, 1.5, 1e-6);
  EXPECT_NEAR(s.p75, 2.5, 1e-6);
}

}  // namespace
}  // namespace mojo::engine
