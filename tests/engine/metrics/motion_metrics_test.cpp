#include "engine/metrics/motion_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mojo::engine {
namespace {

TEST(MotionMetrics, MultimodalGroupsUseTheThresholdOnTheLastObservedFrame) {
  // Three sequences, D = 2: last frames (0, 0), (0.3, 0.4) (distance 0.5: included), (1, 0).
  const std::vector<float> last = {0, 0, 0.3f, 0.4f, 1, 0};
  auto g = multimodalGroups(last, 3, 2, 0.5 + 1e-6);
  EXPECT_EQ(g[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(g[1], (std::vector<int>{0, 1}));
  EXPECT_EQ(g[2], (std::vector<int>{2}));
  // MMADE of one sample (K = 1, T = 1, D = 1) at 1 against futures 0 and 3: mean(1, 2) = 1.5.
  const float pred[] = {1};
  const float a[] = {0}, b[] = {3};
  double mmade = 0, mmfde = 0;
  multimodalErrors(pred, 1, 1, 1, {a, b}, &mmade, &mmfde);
  EXPECT_DOUBLE_EQ(mmade, 1.5);
  EXPECT_DOUBLE_EQ(mmfde, 1.5);
}

TEST(MotionMetrics, SpectrumEntropyOfConstantAndAlternatingSignals) {
  // A constant signal has all its power in band 0: entropy ~ 0 (the 1e-6 floor adds a little).
  const int T = 8;
  std::vector<float> c(T, 1.0f), alt(T), noise(T);
  for (int t = 0; t < T; ++t) alt[t] = (t % 2) ? 1.f : -1.f;
  EXPECT_LT(spectrumEntropy(c.data(), 1, T, 1), 1e-4);
  // Alternating: all power at k = T/2 (one bin of the two-sided spectrum): also ~0.
  EXPECT_LT(spectrumEntropy(alt.data(), 1, T, 1), 1e-4);
  // A unit impulse has a flat spectrum: entropy ln T.
  std::vector<float> impulse(T, 0.f);
  impulse[0] = 1;
  EXPECT_NEAR(spectrumEntropy(impulse.data(), 1, T, 1), std::log(T), 1e-5);
  EXPECT_NEAR(frequencySpectraEntropy(impulse.data(), 1, c.data(), T, 1), std::log(T) / T, 1e-4);
}

TEST(MotionMetrics, FootSkatingNeedsBothHeelsLowAndMoving) {
  auto frame = [](double lx, double lz, double rx, double rz) {
    return std::vector<Eigen::Vector3d>{Eigen::Vector3d(lx, 0, lz), Eigen::Vector3d(rx, 0, rz)};
  };
  std::vector<std::vector<Eigen::Vector3d>> f = {
      frame(0, 0.01, 0, 0.01),         // last observed
      frame(0.01, 0.01, 0.01, 0.02),   // both low, both moved 1 cm: skating
      frame(0.02, 0.01, 0.01, 0.02),   // right heel still: no
      frame(0.03, 0.10, 0.02, 0.02),   // left heel high: no
      frame(0.04, 0.01, 0.03, 0.01)};  // both low, both moved 1 cm: skating
  EXPECT_DOUBLE_EQ(footSkatingRatio(f, 0, 1), 2.0 / 4.0);
}

TEST(MotionMetrics, BoneDeformationSumsLimbLengthSpreads) {
  std::vector<std::vector<Eigen::Vector3d>> j(
      2, std::vector<Eigen::Vector3d>(22, Eigen::Vector3d::Zero()));
  for (auto& f : j)
    for (int k = 0; k < 22; ++k) f[k] = Eigen::Vector3d(k, 0, 0);
  EXPECT_NEAR(boneDeformation(j), 0, 1e-12);       // rigid
  j[1][20] = j[1][18] + Eigen::Vector3d(0, 3, 0);  // bone (18, 20): lengths 2 then 3 -> std 0.5
  EXPECT_NEAR(boneDeformation(j), 0.5, 1e-12);
}

}  // namespace
}  // namespace mojo::engine
