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
  for (const char* v : {"mojo", "mojo_dct", "vae_dct", "vanilla", "dlow", "mojo+carry"}) {
    torch::manual_seed(3);
    const std::string name = v;
    const bool carry = name == "mojo+carry";
    auto o = *CvaeOptions::preset(carry ? "mojo" : name, 123);
    o.carry_velocity = carry;
    Cvae m(o);
    m->eval();
    torch::NoGradGuard g;
    const int K = 7, P = o.past_frames, F = o.future_frames;
    auto x = 0.3 * torch::randn({P, K, 123});
    auto h = m->encodePast(x);
    auto z = torch::randn({o.latentSteps(), K, o.latent_dims});
    const auto reference = m->decodeFast(x, h, z);  // [F, K, D]
    DecoderKernel kernel(m->kernelWeights());
    auto batch = m->startKernel(kernel, h, z, x[P - 2]);
    const auto y0 = x[P - 1].contiguous();
    std::vector<float> y(static_cast<std::size_t>(F) * K * 123);
    batch.run(y0.data_ptr<float>(), y.data());
    // Float rounding relative to the output's size (carry_velocity integrates a velocity).
    const double scale = 1 + reference.abs().max().item<double>();
    EXPECT_LT(maxDifference(y, reference), 1e-5 * scale) << v;
    // The output moves (a kernel that returned y_prev would not differ from the history).
    EXPECT_GT(maxDifference(y, x[P - 1].unsqueeze(0).expand({F, K, 123})), 1e-3) << v;
  }
}

TEST(DecoderKernel, StepByStepWithAChangedInputMatchesFastStep) {
  for (bool carry : {false, true}) {
    torch::manual_seed(5);
    auto o = *CvaeOptions::preset("mojo", 123);
    o.carry_velocity = carry;
    Cvae m(o);
    m->eval();
    torch::NoGradGuard g;
    const int K = 50, D = 123, P = o.past_frames;
    auto x = 0.3 * torch::randn({P, 1, D});
    auto h = m->encodePast(x).expand({K, -1}).contiguous();
    auto z = torch::randn({o.latentSteps(), K, o.latent_dims});
    const auto before = x[P - 2].expand({K, D}).contiguous();
    DecoderKernel kernel(m->kernelWeights());
    auto batch = m->startKernel(kernel, h, z, before);
    auto reference = m->startFastDecode(h, z, before);
    torch::Tensor y_prev = x[P - 1].expand({K, D}).contiguous();
    std::vector<float> y(static_cast<std::size_t>(K) * D);
    for (int i = 0; i < o.future_frames; ++i) {
      const auto want = m->fastStep(&reference, i, y_prev);
      batch.step(i, y_prev.data_ptr<float>(), y.data());
      ASSERT_LT(maxDifference(y, want), 1e-5) << "frame " << i << " carry " << carry;
      // As a projection would: the next step sees other markers than the decoder's.
      y_prev = (want + 0.01 * torch::randn_like(want)).contiguous();
    }
  }
}

// With a zero output layer the decoder's delta is 0: a plain residual decoder stands still and
// carry_velocity moves every point on by the history's last horizontal centroid step (computed
// here by hand), in decode (training), decodeFast and the kernel alike.
TEST(DecoderKernel, CarryVelocityContinuesTheCentroidsGroundStep) {
  torch::manual_seed(7);
  auto o = *CvaeOptions::preset("mojo", 9);  // 3 points
  o.hidden = 8, o.decoder_mlp = {6}, o.encoder_mlp = {6}, o.future_frames = 5, o.past_frames = 3;
  o.carry_velocity = true;
  Cvae m(o);
  m->eval();
  torch::NoGradGuard g;
  for (auto& p : m->named_parameters()) {
    if (p.key().rfind("decoder_out.", 0) == 0) p.value().zero_();
  }
  // Three points; the last observed step moves them by (+0.1, -0.2, +0.3), (0, 0, 0) and
  // (+0.2, +0.2, -0.3): centroid step (0.1, 0, 0) once the vertical part is dropped.
  auto x = torch::zeros({3, 1, 9});
  x[1] = torch::tensor({1.0f, 2.0f, 0.5f, -1.0f, 0.0f, 1.5f, 0.0f, 1.0f, 0.9f});
  x[2] = x[1] + torch::tensor({0.1f, -0.2f, 0.3f, 0.0f, 0.0f, 0.0f, 0.2f, 0.2f, -0.3f});
  auto h = m->encodePast(x);
  auto z = torch::randn({o.latentSteps(), 1, o.latent_dims});
  auto expected = torch::zeros({5, 1, 9});
  for (int i = 0; i < 5; ++i) {
    expected[i] = x[2];
    for (int p = 0; p < 3; ++p) expected[i][0][3 * p] += 0.1f * (i + 1);
  }
  EXPECT_TRUE(torch::allclose(m->decode(x, h, z), expected, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(m->decodeFast(x, h, z), expected, 1e-5, 1e-6));
  DecoderKernel kernel(m->kernelWeights());
  auto batch = m->startKernel(kernel, h, z, x[1]);
  std::vector<float> y(5 * 9);
  batch.run(x[2].contiguous().data_ptr<float>(), y.data());
  EXPECT_LT(maxDifference(y, expected), 1e-6);
  // Without the frame before, the kernel refuses to start.
  EXPECT_THROW(m->startKernel(kernel, h, z), std::invalid_argument);
  // The option is refused where it cannot apply.
  auto bad = o;
  bad.residual = false;
  EXPECT_FALSE(bad.validate().ok());
  bad = o;
  bad.input_dims = 10;
  EXPECT_FALSE(bad.validate().ok());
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
