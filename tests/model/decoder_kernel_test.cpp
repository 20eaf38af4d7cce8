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
  for (const char* v :
       {"mojo", "mojo_dct", "vae_dct", "vanilla", "dlow", "mojo+carry", "mojo+carry history"}) {
    torch::manual_seed(3);
    const std::string name = v;
    const bool carry = name.rfind("mojo+carry", 0) == 0;
    auto o = *CvaeOptions::preset(carry ? "mojo" : name, 123);
    o.carry_velocity = carry;
    if (name == "mojo+carry history") o.carry_mode = "history";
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
  for (int carry : {0, 1, 2}) {  // off, running, history
    torch::manual_seed(5);
    auto o = *CvaeOptions::preset("mojo", 123);
    o.carry_velocity = carry > 0;
    if (carry == 2) o.carry_mode = "history";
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

// The output layer set to a constant delta c = (0.05, 0, 0) per point: carry_velocity adds the
// horizontal centroid step v of the history's last frame (computed here by hand) to c. With
// carry_mode "history" every frame moves by v + c; with "running" the carried step is the
// decoder's own last one, so it grows by c a frame. The same numbers in decode (training),
// decodeFast and the kernel; a plain residual decoder moves by c alone.
TEST(DecoderKernel, CarryVelocityAddsTheCentroidsGroundStep) {
  for (const char* mode : {"history", "running", "off"}) {
    torch::manual_seed(7);
    auto o = *CvaeOptions::preset("mojo", 9);  // 3 points
    o.hidden = 8, o.decoder_mlp = {6}, o.encoder_mlp = {6}, o.future_frames = 5, o.past_frames = 3;
    o.carry_velocity = std::string(mode) != "off";
    if (o.carry_velocity) o.carry_mode = mode;
    Cvae m(o);
    m->eval();
    torch::NoGradGuard g;
    for (auto& p : m->named_parameters()) {
      if (p.key() == "decoder_out.weight") p.value().zero_();
      if (p.key() == "decoder_out.bias")
        p.value().copy_(torch::tensor({0.05f, 0.0f, 0.0f}).repeat({3}));
    }
    // The last observed step moves the points by (+0.1, -0.2, +0.3), (0, 0, 0) and (+0.2, +0.2,
    // -0.3): centroid step (0.1, 0, 0) once the vertical part is dropped.
    auto x = torch::zeros({3, 1, 9});
    x[1] = torch::tensor({1.0f, 2.0f, 0.5f, -1.0f, 0.0f, 1.5f, 0.0f, 1.0f, 0.9f});
    x[2] = x[1] + torch::tensor({0.1f, -0.2f, 0.3f, 0.0f, 0.0f, 0.0f, 0.2f, 0.2f, -0.3f});
    auto h = m->encodePast(x);
    auto z = torch::randn({o.latentSteps(), 1, o.latent_dims});
    auto expected = torch::zeros({5, 1, 9});
    for (int i = 0; i < 5; ++i) {
      const double n = i + 1;
      double dx = 0.05 * n;  // off: c per frame
      if (std::string(mode) == "history") dx = 0.15 * n;
      if (std::string(mode) == "running") dx = 0.1 * n + 0.05 * n * (n + 1) / 2;
      expected[i] = x[2];
      for (int p = 0; p < 3; ++p) expected[i][0][3 * p] += dx;
    }
    EXPECT_TRUE(torch::allclose(m->decode(x, h, z), expected, 1e-5, 1e-6)) << mode;
    EXPECT_TRUE(torch::allclose(m->decodeFast(x, h, z), expected, 1e-5, 1e-6)) << mode;
    DecoderKernel kernel(m->kernelWeights());
    auto batch = m->startKernel(kernel, h, z, x[1]);
    std::vector<float> y(5 * 9);
    batch.run(x[2].contiguous().data_ptr<float>(), y.data());
    EXPECT_LT(maxDifference(y, expected), 1e-6) << mode;
    // Without the frame before, a carrying kernel refuses to start.
    if (o.carry_velocity) {
      EXPECT_THROW(m->startKernel(kernel, h, z), std::invalid_argument);
    }
  }
  // The option is refused where it cannot apply.
  auto o = *CvaeOptions::preset("mojo", 9);
  o.carry_velocity = true;
  EXPECT_TRUE(o.validate().ok());
  auto bad = o;
  bad.residual = false;
  EXPECT_FALSE(bad.validate().ok());
  bad = o;
  bad.input_dims = 10;
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_FALSE(CvaeOptions::fromJson(R"({"carry_mode": "sometimes"})").ok());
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
