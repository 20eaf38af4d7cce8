#include "engine/metrics/prediction_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mojo::engine {
namespace {

TEST(PredictionMetrics, HandComputedCase) {
  // K = 2 samples, T = 2 frames, D = 2. gt = 0.
  // sample 0: frames (3, 4), (0, 0): per-frame norms 5, 0 -> ADE 2.5, FDE 0.
  // sample 1: frames (1, 0), (0, 2): norms 1, 2 -> ADE 1.5, FDE 2.
  const float pred[] = {3, 4, 0, 0, 1, 0, 0, 2};
  const float gt[] = {0, 0, 0, 0};
  auto m = sampleSetMetrics(pred, gt, 2, 2, 2);
  EXPECT_DOUBLE_EQ(m.ade, 1.5);
  EXPECT_DOUBLE_EQ(m.fde, 0.0);  // the min over samples, per metric
  // Diversity: |(3,4,0,0) - (1,0,0,2)| = sqrt(4 + 16 + 0 + 4).
  EXPECT_DOUBLE_EQ(m.diversity, std::sqrt(24.0));
  auto one = sampleSetMetrics(pred, gt, 1, 2, 2);
  EXPECT_DOUBLE_EQ(one.diversity, 0.0);
  EXPECT_DOUBLE_EQ(one.ade, 2.5);
}

}  // namespace
}  // namespace mojo::engine
