#include "model/dlow.h"

#include <gtest/gtest.h>

namespace mojo::model {
namespace {

TEST(Dlow, HeadsSharedNoiseAndHighBands) {
  torch::manual_seed(1);
  auto c = *CvaeOptions::preset("mojo", 12);
  c.past_frames = 4, c.future_frames = 10;
  DlowOptions o;
  o.bands = 3;
  o.samples = 5;
  Dlow q(o, c);
  auto x = torch::randn({4, 2, 12});
  auto [a, b] = q->forward(x);
  EXPECT_EQ(a.sizes(), (std::vector<int64_t>{3, 2, 5, 16}));
  // The L heads do not share parameters: 2 heads per band.
  int heads = 0;
  for (const auto& p : q->named_parameters())
    heads += p.key().find("heads_") == 0 && p.key().find("weight") != std::string::npos;
  EXPECT_EQ(heads, 6);
  // With a = 0 and b = 0 the K samples of an input share the low bands (one eps).
  auto zero = torch::zeros_like(a);
  auto eps = torch::randn({3, 2, 16});
  auto z = q->latents(zero, zero, eps);
  EXPECT_EQ(z.sizes(), (std::vector<int64_t>{10, 10, 16}));
  for (int k = 1; k < 5; ++k) EXPECT_TRUE(torch::allclose(z[0][k], z[0][0]));
  EXPECT_TRUE(torch::allclose(z[1][7], eps[1][1]));
  // High bands are independent per sample.
  EXPECT_FALSE(torch::allclose(z[5][0], z[5][1]));
  // z = exp(a / 2) eps + b.
  auto z2 = q->latents(torch::full_like(a, 2.0), torch::ones_like(b), eps);
  EXPECT_TRUE(torch::allclose(z2[2][3], std::exp(1.0) * eps[2][0] + 1, 1e-5, 1e-5));
}

TEST(Dlow, LossTermsAndOptions) {
  torch::manual_seed(2);
  auto c = *CvaeOptions::preset("mojo", 6);
  c.past_frames = 3, c.future_frames = 6;
  Cvae cvae(c);
  DlowOptions o;
  o.bands = 2, o.samples = 4;
  Dlow q(o, c);
  auto t = q->loss(cvae, torch::randn({3, 2, 6}), torch::randn({6, 2, 6}));
  EXPECT_TRUE(std::isfinite(t.total.item<double>()));
  EXPECT_GT(t.diversity, 0);
  EXPECT_LE(t.diversity, 1);
  EXPECT_GT(t.reconstruction, 0);
  t.total.backward();
  DlowOptions bad = o;
  bad.bands = 7;
  EXPECT_FALSE(bad.validate(c).ok());
  auto g = *CvaeOptions::preset("vanilla", 6);
  bad.bands = 2;
  EXPECT_FALSE(bad.validate(g).ok());  // one global latent: L = 1
  bad.bands = 1;
  EXPECT_TRUE(bad.validate(g).ok());
  auto back = DlowOptions::fromJson(o.toJson());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->toJson(), o.toJson());
  EXPECT_FALSE(DlowOptions::fromJson("{\"band\": 3}").ok());
}

}  // namespace
}  // namespace mojo::model
