#include "model/cvae.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "model/checkpoint.h"
#include "model/loaded_model.h"
#include "tests/test_util.h"

namespace mojo::model {
namespace {

TEST(Cvae, ParameterCountsOfEveryVariant) {
  // MOJO with D = 123, H = 256: about 1.66 M (docs/method.md section 3).
  auto mojo = CvaeOptions::preset("mojo", 123);
  ASSERT_TRUE(mojo.ok());
  EXPECT_EQ(parameterCount(*Cvae(*mojo)), 1658031);
  // MOJO-DCT has the same layers (the DCT is a fixed buffer).
  EXPECT_EQ(parameterCount(*Cvae(*CvaeOptions::preset("mojo_dct", 123))), 1658031);
  for (const char* v : {"vae_dct", "vanilla", "dlow"}) {
    auto o = CvaeOptions::preset(v, 201);
    ASSERT_TRUE(o.ok()) << v;
    EXPECT_GT(parameterCount(*Cvae(*o)), 100000) << v;
  }
  EXPECT_FALSE(CvaeOptions::preset("nope", 123).ok());
}

TEST(Cvae, ShapesOfEncodeAndDecode) {
  torch::manual_seed(0);
  for (const char* v : {"mojo", "mojo_dct", "vae_dct", "vanilla", "dlow"}) {
    auto o = *CvaeOptions::preset(v, 66);
    o.past_frames = 5, o.future_frames = 7;
    Cvae m(o);
    auto x = torch::randn({5, 3, 66}), y = torch::randn({7, 3, 66});
    auto out = m->forward(x, y);
    EXPECT_EQ(out.y.sizes(), (std::vector<int64_t>{7, 3, 66})) << v;
    EXPECT_EQ(out.mu.size(0), o.latentSteps()) << v;
    EXPECT_EQ(out.mu.size(2), o.latent_dims) << v;
    auto terms = m->loss(x, y, out);
    EXPECT_TRUE(std::isfinite(terms.total.item<double>())) << v;
  }
}

TEST(Cvae, ResidualDecoderStartsFromTheLastObservedFrame) {
  auto o = *CvaeOptions::preset("mojo", 6);
  o.past_frames = 3, o.future_frames = 4;
  Cvae m(o);
  // Zero the output layer: every delta is 0, so every predicted frame equals x[-1].
  torch::NoGradGuard g;
  for (auto& p : m->named_parameters()) {
    if (p.key().rfind("decoder_out", 0) == 0) p.value().zero_();
  }
  auto x = torch::randn({3, 2, 6});
  auto h = m->encodePast(x);
  auto y = m->decode(x, h, torch::randn({4, 2, o.latent_dims}));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(torch::allclose(y[i], x[2]));
}

TEST(Cvae, FastInferenceDecodeMatchesTheTrainingDecode) {
  torch::manual_seed(4);
  for (const char* v : {"mojo", "vae_dct", "vanilla"}) {
    auto o = *CvaeOptions::preset(v, 9);
    o.past_frames = 4, o.future_frames = 6;
    Cvae m(o);
    torch::NoGradGuard g;
    auto x = torch::randn({4, 5, 9});
    auto h = m->encodePast(x);
    auto z = torch::randn({o.latentSteps(), 5, o.latent_dims});
    EXPECT_TRUE(torch::allclose(m->decode(x, h, z), m->decodeFast(x, h, z), 1e-5, 1e-5)) << v;
  }
}

TEST(Cvae, LossTermsOnHandComputedCases) {
  auto o = *CvaeOptions::preset("mojo", 2);
  o.past_frames = 1, o.future_frames = 3;
  Cvae m(o);
  // y = 0, reconstruction = 1 everywhere: L1 mean 1; velocity 0; mu = 0, logvar = 0: KLD 0.
  auto x = torch::zeros({1, 1, 2}), y = torch::zeros({3, 1, 2});
  CvaeForward out{torch::ones({3, 1, 2}), torch::zeros({3, 1, o.latent_dims}),
                  torch::zeros({3, 1, o.latent_dims})};
  auto t = m->loss(x, y, out);
  EXPECT_DOUBLE_EQ(t.reconstruction, 1.0);
  EXPECT_DOUBLE_EQ(t.velocity, 0.0);
  EXPECT_DOUBLE_EQ(t.kld, 0.0);
  EXPECT_NEAR(t.total.item<double>(), 1.0, 1e-7);
  // A ramp reconstruction 0, 1, 2 (per coordinate): L1 mean 1, velocity |0 - 1| = 1.
  out.y = torch::arange(3).to(torch::kFloat32).view({3, 1, 1}).expand({3, 1, 2}).contiguous();
  t = m->loss(x, y, out);
  EXPECT_DOUBLE_EQ(t.reconstruction, 1.0);
  EXPECT_DOUBLE_EQ(t.velocity, 1.0);
  EXPECT_NEAR(t.total.item<double>(), 1.0 + 3.0 * 1.0, 1e-6);
  // mu = 1: KLD = 0.5 mean(mu^2) = 0.5, robust sqrt(1 + 0.25) - 1.
  out.mu = torch::ones_like(out.mu);
  t = m->loss(x, y, out);
  EXPECT_DOUBLE_EQ(t.kld, 0.5);
  EXPECT_NEAR(t.total.item<double>(), 4.0 + std::sqrt(1.25) - 1, 1e-6);
  // A KL warm-up's scale multiplies the KLD's weight only: the terms stay unweighted.
  t = m->loss(x, y, out, nullptr, 0.25);
  EXPECT_DOUBLE_EQ(t.kld, 0.5);
  EXPECT_NEAR(t.total.item<double>(), 4.0 + 0.25 * (std::sqrt(1.25) - 1), 1e-6);
  EXPECT_NEAR(t.total_value, 4.0 + 0.25 * (std::sqrt(1.25) - 1), 1e-6);
  t = m->loss(x, y, out, nullptr, 0.0);
  EXPECT_NEAR(t.total.item<double>(), 4.0, 1e-6);
}

TEST(Cvae, LatentDctIsOrthonormal) {
  auto o = *CvaeOptions::preset("mojo", 3);
  Cvae m(o);
  auto z = torch::randn({45, 2, 16});
  // One band only: the per-frame latents are that band's cosine.
  auto band = torch::zeros({45, 1, 1});
  band[2] = 1;
  auto frames = m->latentsPerFrame(band);
  EXPECT_NEAR(frames.pow(2).sum().item<double>(), 1.0, 1e-5);
  EXPECT_NEAR(m->latentsPerFrame(z).pow(2).sum().item<double>(), z.pow(2).sum().item<double>(),
              1e-2);
}

TEST(CvaeOptions, JsonRoundTripAndErrors) {
  auto o = *CvaeOptions::preset("vae_dct", 123);
  auto back = CvaeOptions::fromJson(o.toJson());
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->toJson(), o.toJson());
  EXPECT_FALSE(CvaeOptions::fromJson("{\"hiddn\": 3}").ok());
  EXPECT_FALSE(CvaeOptions::fromJson("{\"hidden\": \"wide\"}").ok());
  EXPECT_FALSE(CvaeOptions::fromJson("{\"latent_mode\": \"global\", \"dct\": true}").ok());
  EXPECT_FALSE(CvaeOptions::fromJson("[1]").ok());
}

// A model file whose metadata disagrees with its weights (another GRU width, other frames) is
// refused when loaded, naming the weights and both shapes; the same file with honest metadata
// loads.
TEST(LoadedModel, MetadataThatDisagreesWithTheWeightsIsRefused) {
  test::TempDir dir;
  CvaeOptions o = *CvaeOptions::preset("mojo", 123);
  o.hidden = 32;
  o.encoder_mlp = {16};
  o.decoder_mlp = {16};
  Cvae net(o);
  auto meta = [&](const std::string& cvae_json, int past) {
    return nlohmann::json{{"format", "mojo-model"},
                          {"version", 1},
                          {"kind", "cvae"},
                          {"representation", "CMU41"},
                          {"past_frames", past},
                          {"future_frames", 45},
                          {"cvae", nlohmann::json::parse(cvae_json)}}
        .dump();
  };
  const std::string good = dir.file("good.pt"), wide = dir.file("wide.pt"),
                    frames = dir.file("frames.pt");
  ASSERT_TRUE(saveModelFile(good, meta(o.toJson(), 15), {{"model", net.get()}}).ok());
  EXPECT_TRUE(loadTrainedModel(good).ok());
  CvaeOptions w = o;
  w.hidden = 64;
  ASSERT_TRUE(saveModelFile(wide, meta(w.toJson(), 15), {{"model", net.get()}}).ok());
  auto bad = loadTrainedModel(wide);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("metadata and weights disagree"), std::string::npos)
      << bad.error().message();
  ASSERT_TRUE(saveModelFile(frames, meta(o.toJson(), 10), {{"model", net.get()}}).ok());
  bad = loadTrainedModel(frames);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("past/future frames"), std::string::npos)
      << bad.error().message();
}

}  // namespace
}  // namespace mojo::model
