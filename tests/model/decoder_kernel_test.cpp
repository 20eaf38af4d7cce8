// The Eigen decoder kernel against LibTorch's decodeFast (the reference): every variant, full-size
// MOJO weights, step by step with a changed y_prev (as recursive projection does), and bad input.
#include "model/decoder_kernel.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "model/cvae.h"

namespace mojo::model {
namespace {

// max |a - b| of the kernel's [F, K, D] output against a LibTorch tensor [F, K, D].
double maxDifference(const std::vector<float>& a, const torch::Tensor& b) {
  const auto c = b.contiguous();
  EXPECT_EQ(static_cast<int64_t>(a.size()), c.numel());
  double worst = 0;
  const float* p = c.data_ptr<float>();
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double(std::abs(a[i] - p[i])));
  return worst;
}

TEST(DecoderKernel, MatchesDecodeFastForEveryVariant) {
  for (const char* v : {"mojo", "mojo_dct", "vae_dct", "vanilla", "dlow"}) {
    torch::manual_seed(3);
    auto o = *CvaeOptions::preset(v, 123);
    Cvae m(o);
    m->eval();
    torch::NoGradGuard g;
    const int K = 7, P = o.past_frames, F = o.future_frames;
    auto x = 0.3 * torch::randn({P, K, 123});
    auto h = m->encodePast(x);
    auto z = torch::randn({o.latentSteps(), K, o.latent_dims});
    const auto reference = m->decodeFast(x, h, z);  // [F, K, D]
    DecoderKernel kernel(m->kernelWeights());
    auto batch = m->startKernel(kernel, h, z);
    const auto y0 = x[P - 1].contiguous();
    std::vector<float> y(static_cast<std::size_t>(F) * K * 123);
    batch.run(y0.data_ptr<float>(), y.data());
    EXPECT_LT(maxDifference(y, reference), 1e-5) << v;
    // The output moves (a kernel that returned y_prev would not differ from the history).
    EXPECT_GT(maxDifference(y, x[P - 1].unsqueeze(0).expand({F, K, 123})), 1e-3) << v;
  }
}

TEST(DecoderKernel, StepByStepWithAChangedInputMatchesFastStep) {
  torch::manual_seed(5);
  auto o = *CvaeOptions::preset("mojo", 123);
  Cvae m(o);
  m->eval();
  torch::NoGradGuard g;
  const int K = 50, D = 123;
  auto x = 0.3 * torch::randn({o.past_frames, 1, D});
  auto h = m->encodePast(x).expand({K, -1}).contiguous();
  auto z = torch::randn({o.latentSteps(), K, o.latent_dims});
  DecoderKernel kernel(m->kernelWeights());
  auto batch = m->startKernel(kernel, h, z);
  auto reference = m->startFastDecode(h, z);
  torch::Tensor y_prev = x[o.past_frames - 1].expand({K, D}).contiguous();
  std::vector<float> y(static_cast<std::size_t>(K) * D);
  for (int i = 0; i < o.future_frames; ++i) {
    const auto want = m->fastStep(&reference, i, y_prev);
    batch.step(i, y_prev.data_ptr<float>(), y.data());
    ASSERT_LT(maxDifference(y, want), 1e-5) << "frame " << i;
    // As a projection would: the next step sees other markers than the decoder's.
    y_prev = (want + 0.01 * torch::randn_like(want)).contiguous();
  }
}

TEST(DecoderKernel, RefusesInconsistentWeightsAndInputs) {
  auto o = *CvaeOptions::preset("mojo", 9);
  o.hidden = 8, o.decoder_mlp = {6}, o.encoder_mlp = {6};
  Cvae m(o);
  auto w = m->kernelWeights();
  EXPECT_TRUE(w.check().empty()) << w.check();
  auto bad = w;
  bad.w_y.pop_back();
  EXPECT_NE(bad.check().find("w_y"), std::string::npos);
  EXPECT_THROW(DecoderKernel{bad}, std::invalid_argument);
  bad = w;
  bad.head.back().out = 5;
  EXPECT_FALSE(bad.check().empty());
  DecoderKernel kernel(w);
  std::vector<float> state(2 * 8, 0.f);
  std::vector<float> latents(3 * 2 * o.latent_dims, 0.f);
  EXPECT_THROW(kernel.start(0, 3, state.data(), latents.data(), state.data()),
               std::invalid_argument);
  auto batch = kernel.start(2, 3, state.data(), latents.data(), state.data());
  std::vector<float> y(2 * 9, 0.f);
  EXPECT_THROW(batch.step(3, y.data(), y.data()), std::out_of_range);
  EXPECT_NO_THROW(batch.step(0, y.data(), y.data()));
}

}  // namespace
}  // namespace mojo::model
