#include "model/dlow.h"

#include <gtest/gtest.h>

#include "model/dlow_neighbours.h"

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

// Neighbours by the last observed frame: itself excluded, the nearest first, within the radius.
TEST(Dlow, NeighboursStartAlike) {
  // 5 windows of 2 past + 1 future frames, D = 2; the last observed frames (frame 1) lie on a line
  // at x = 0, 0.1, 0.3, 2, 2.05; each future frame holds (row, 10 row).
  auto w = torch::zeros({5, 3, 2});
  const float xs[5] = {0.f, 0.1f, 0.3f, 2.f, 2.05f};
  for (int r = 0; r < 5; ++r) {
    w[r][1][0] = xs[r];
    w[r][2][0] = static_cast<float>(r), w[r][2][1] = 10.f * r;
  }
  const auto idx = torch::tensor(std::vector<int64_t>{0, 3}, torch::kInt64);
  const auto nb = findNeighbours(w, idx, 2, 1, 3, 0.5);
  ASSERT_EQ(nb.futures.sizes(), (std::vector<int64_t>{1, 2, 3, 2}));
  ASSERT_EQ(nb.mask.sizes(), (std::vector<int64_t>{2, 3}));
  // Window 0: rows 1 (0.1 away) and 2 (0.3); row 3 is 2 away, outside the radius.
  EXPECT_EQ(nb.mask[0][0].item<float>(), 1.f);
  EXPECT_EQ(nb.mask[0][1].item<float>(), 1.f);
  EXPECT_EQ(nb.mask[0][2].item<float>(), 0.f);
  EXPECT_EQ(nb.futures[0][0][0][0].item<float>(), 1.f);
  EXPECT_EQ(nb.futures[0][0][1][1].item<float>(), 20.f);
  EXPECT_EQ(nb.futures[0][0][2][0].item<float>(), 0.f);  // padding is zero
  // Window 3: only row 4 (0.05 away).
  EXPECT_EQ(nb.mask[1].sum().item<float>(), 1.f);
  EXPECT_EQ(nb.futures[0][1][0][1].item<float>(), 40.f);
  // More slots than other windows: the rest is padding.
  const auto few = findNeighbours(w.slice(0, 0, 2), idx.slice(0, 0, 1), 2, 1, 3, 0.5);
  EXPECT_EQ(few.mask.sum().item<float>(), 1.f);
}

// The neighbour term: a neighbour equal to the window's own future scores what the reconstruction
// does; padding slots count for nothing; the total grows by its weighted value.
TEST(Dlow, NeighbourTermIsTheBestSampleOfEachNeighbour) {
  torch::manual_seed(3);
  auto c = *CvaeOptions::preset("mojo", 6);
  c.past_frames = 3, c.future_frames = 6;
  Cvae cvae(c);
  DlowOptions o;
  o.bands = 2, o.samples = 4, o.neighbours = 2, o.neighbour_weight = 0.5;
  Dlow q(o, c);
  const auto x = torch::randn({3, 2, 6}), y = torch::randn({6, 2, 6});
  const auto eps = torch::randn({2, 2, 16});
  const auto high = torch::randn({c.latentSteps() - 2, 2 * 4, 16});
  DlowNeighbours nb;
  nb.futures = torch::stack({y, y + 100.0}, 2);  // [F, B, 2, D]
  nb.mask = torch::tensor({1.f, 0.f, 1.f, 0.f}).view({2, 2});
  const auto with = q->loss(cvae, x, y, nullptr, eps, high, &nb);
  const auto without = q->loss(cvae, x, y, nullptr, eps, high);
  EXPECT_NEAR(with.neighbours, with.reconstruction, 1e-4 * with.reconstruction);
  EXPECT_NEAR(with.reconstruction, without.reconstruction, 1e-6 * with.reconstruction);
  EXPECT_NEAR(with.total_value - without.total_value,
              o.reconstruction_weight * o.neighbour_weight * with.neighbours,
              1e-4 * with.total_value);
  // The far neighbour, once counted, averages in: (rec + its best-sample error) / 2.
  nb.mask = torch::ones({2, 2});
  const auto both = q->loss(cvae, x, y, nullptr, eps, high, &nb);
  DlowNeighbours far;
  far.futures = torch::stack({y + 100.0, y}, 2);
  far.mask = torch::tensor({1.f, 0.f, 1.f, 0.f}).view({2, 2});
  const double far_best = q->loss(cvae, x, y, nullptr, eps, high, &far).neighbours;
  EXPECT_GT(far_best, 100.0 * 6 * 6 * 0.9);
  EXPECT_NEAR(both.neighbours, (with.reconstruction + far_best) / 2, 1e-4 * far_best);
  EXPECT_EQ(without.neighbours, 0.0);
}

}  // namespace
}  // namespace mojo::model
