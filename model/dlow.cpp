#include "model/dlow.h"

#include "model/distributed.h"

namespace mojo::model {

DlowImpl::DlowImpl(const DlowOptions& o, const CvaeOptions& cvae) : options_(o), cvae_(cvae) {
  TORCH_CHECK(o.validate(cvae).ok(), "invalid DLow options: ", o.validate(cvae).error().message());
  rnn_ = register_module("q_rnn", torch::nn::GRU(torch::nn::GRUOptions(cvae.input_dims, o.hidden)));
  mlp_ = register_module("q_mlp", tanhMlp(o.hidden, o.mlp));
  for (int l = 0; l < o.bands; ++l) {
    heads_a_->push_back(torch::nn::Linear(o.mlp.back(), cvae.latent_dims * o.samples));
    heads_b_->push_back(torch::nn::Linear(o.mlp.back(), cvae.latent_dims * o.samples));
  }
  register_module("heads_logvar", heads_a_);
  register_module("heads_mean", heads_b_);
}

std::pair<torch::Tensor, torch::Tensor> DlowImpl::forward(const torch::Tensor& x) {
  auto [out, h] = rnn_->forward(x);
  const auto f = mlp_->forward(h[0]);  // [B, 512]
  const int64_t B = x.size(1), K = options_.samples, L = cvae_.latent_dims;
  std::vector<torch::Tensor> a, b;
  for (int l = 0; l < options_.bands; ++l) {
    a.push_back(heads_a_[l]->as<torch::nn::Linear>()->forward(f).view({B, K, L}));
    b.push_back(heads_b_[l]->as<torch::nn::Linear>()->forward(f).view({B, K, L}));
  }
  return {torch::stack(a), torch::stack(b)};
}

torch::Tensor DlowImpl::latents(const torch::Tensor& a, const torch::Tensor& b,
                                const torch::Tensor& eps, torch::Tensor high) const {
  const int64_t Lb = a.size(0), B = a.size(1), K = a.size(2), L = a.size(3);
  const auto low = (torch::exp(0.5 * a) * eps.unsqueeze(2) + b).reshape({Lb, B * K, L});
  const int64_t rest = cvae_.latentSteps() - Lb;
  if (rest == 0) return low;
  if (!high.defined()) high = torch::randn({rest, B * K, L}, a.options());
  return torch::cat({low, high}, 0);
}

DlowLossTerms DlowImpl::loss(Cvae& cvae, const torch::Tensor& x, const torch::Tensor& y,
                             const BatchShard* shard, const torch::Tensor& eps_given,
                             const torch::Tensor& high, const DlowNeighbours* neighbours) {
  const int64_t B = x.size(1), K = options_.samples, F = y.size(0), D = y.size(2);
  auto [a, b] = forward(x);
  const auto eps =
      eps_given.defined() ? eps_given : torch::randn({a.size(0), B, a.size(3)}, a.options());
  const auto z = latents(a, b, eps, high);
  // Decode every sample: inputs repeated K times (sample k of input b at b * K + k).
  const auto xk = x.unsqueeze(2).expand({-1, -1, K, -1}).reshape({x.size(0), B * K, D});
  const auto h = cvae->encodePast(xk);
  const auto yk = cvae->decode(xk, h, z).view({F, B, K, D});
  DlowLossTerms t;
  // KL(N(b, exp a) || N(0, I)): summed over dims, averaged over samples, bands and batch.
  const auto kl = (0.5 * (a.exp() + b.pow(2) - 1 - a)).sum(-1).mean();
  // Diversity: mean over the K(K-1)/2 pairs of exp(-|Y_i - Y_j|^2 / scale), whole sequences.
  const auto flat = yk.permute({1, 2, 0, 3}).reshape({B, K, F * D});
  const auto d2 = torch::cdist(flat, flat).pow(2);  // [B, K, K]
  const auto iu = torch::triu_indices(K, K, 1);
  const auto pairs = d2.index({torch::indexing::Slice(), iu[0], iu[1]});
  const auto div = torch::exp(-pairs / options_.diversity_scale).mean();
  // Reconstruction: the best of the K samples, L1 summed over time and dims, batch mean.
  const auto err = (yk - y.unsqueeze(2)).abs().sum(std::vector<int64_t>{0, 3});  // [B, K]
  const auto rec = std::get<0>(err.min(1)).mean();
  // Neighbour futures [F, B, M, D]: each one's best sample, L1 summed over time and dims; the
  // mean over an input's neighbours, then over the batch.
  auto nb = torch::zeros({}, rec.options());
  if (neighbours && neighbours->futures.defined() && neighbours->futures.size(2) > 0) {
    const auto& yn = neighbours->futures;  // [F, B, M, D]
    std::vector<torch::Tensor> best;       // M x [B]: one neighbour at a time (memory)
    for (int64_t m = 0; m < yn.size(2); ++m) {
      const auto e = (yk - yn.select(2, m).unsqueeze(2)).abs().sum(std::vector<int64_t>{0, 3});
      best.push_back(std::get<0>(e.min(1)));  // [B, K] -> [B]
    }
    const auto mask = neighbours->mask.to(rec.options());    // [B, M]
    const auto sum = (torch::stack(best, 1) * mask).sum(1);  // [B]
    nb = (sum / mask.sum(1).clamp_min(1.0)).mean();
  }
  // Every term is a batch mean: a shard's share is its fraction of it.
  const double f = shard ? shard->fraction : 1.0;
  const double nb_weight = options_.reconstruction_weight * options_.neighbour_weight;
  const auto unscaled = options_.kl_weight * kl + options_.diversity_weight * div +
                        options_.reconstruction_weight * rec + nb_weight * nb;
  t.total = shard ? f * unscaled : unscaled;
  std::vector<double> v = {f * kl.item<double>(), f * div.item<double>(), f * rec.item<double>(),
                           f * nb.item<double>()};
  if (shard && shard->sum) shard->sum(&v);
  t.kl = v[0], t.diversity = v[1], t.reconstruction = v[2], t.neighbours = v[3];
  t.total_value = shard ? options_.kl_weight * v[0] + options_.diversity_weight * v[1] +
                              options_.reconstruction_weight * v[2] + nb_weight * v[3]
                        : t.total.item<double>();
  return t;
}

}  // namespace mojo::model
