#include "model/dct_basis.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace mojo::model {
namespace {

TEST(DctBasis, IsOrthonormalForMojoLength) {
  auto d = dctMatrix(45, torch::kFloat64);
  ASSERT_EQ(d.sizes(), (std::vector<int64_t>{45, 45}));
  auto eye = torch::eye(45, torch::kFloat64);
  EXPECT_LT((d.matmul(d.t()) - eye).abs().max().item<double>(), 1e-12);
  EXPECT_LT((d.t().matmul(d) - eye).abs().max().item<double>(), 1e-12);
}

TEST(DctBasis, InverseOfForwardAndKnownEntries) {
  auto d = dctMatrix(8, torch::kFloat64);
  auto x = torch::randn({8, 5}, torch::kFloat64);
  auto back = d.t().matmul(d.matmul(x));
  EXPECT_LT((back - x).abs().max().item<double>(), 1e-12);
  // Band 0 is the mean times sqrt(N): every entry sqrt(1/8).
  EXPECT_NEAR(d[0][3].item<double>(), std::sqrt(1.0 / 8), 1e-15);
  EXPECT_NEAR(d[1][0].item<double>(), std::sqrt(2.0 / 8) * std::cos(M_PI / 16), 1e-15);
}

TEST(DctBasis, BandFrequencies) {
  // At 15 fps with 45 frames, the lowest 9 bands cover 0 - 1.33 Hz.
  EXPECT_NEAR(dctBandFrequency(8, 45, 15.0), 1.3333333, 1e-6);
  EXPECT_EQ(dctBandFrequency(0, 45, 15.0), 0.0);
}

TEST(DctBasis, RejectsEmptySize) { EXPECT_THROW(dctMatrix(0), c10::Error); }

}  // namespace
}  // namespace mojo::model
