// DLow's diverse sampling on the lowest L latent bands (docs/method.md section 5): a Q network
// (its own GRU over the past -> MLP 256 -> 1024 -> 512, tanh) with, per band l < L, two heads
// Linear(512 -> 16 K) giving the log-variance a and mean b of K samples. One eps ~ N(0, I) per band
// and input is shared by the K samples: z_lk = exp(a_lk / 2) eps_l + b_lk; bands L.. are N(0, I)
// per sample. For a CVAE with one global latent, L = 1 and that latent is the only "band".
#pragma once

#include <torch/torch.h>

#include "model/cvae.h"
#include "model/dlow_options.h"

namespace mojo::model {

struct BatchShard;

struct DlowLossTerms {
  torch::Tensor total;
  double total_value = 0;  // the global batch's loss (with a BatchShard: over all processes)
  double kl = 0, diversity = 0, reconstruction = 0;
  double neighbours = 0;  // the neighbour futures' best-sample L1 (DlowOptions::neighbours)
};

// Other windows' futures for a batch (DlowOptions::neighbours): futures [F, B, M, D] and mask
// [B, M] (1 where slot m of input b holds a neighbour, 0 where it is padding).
struct DlowNeighbours {
  torch::Tensor futures, mask;
};

class DlowImpl : public torch::nn::Module {
 public:
  DlowImpl(const DlowOptions& options, const CvaeOptions& cvae);

  // a, b: [L, B, K, latent_dims] from the past x [P, B, D].
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x);
  // Latents [S, B * K, latent_dims] (sample k of input b at b * K + k): Q-driven low bands from
  // `eps` [L, B, latent_dims] (shared by the K samples), N(0, I) above. `high` [S - L, B * K,
  // latent_dims] optional (drawn from the global generator when undefined).
  torch::Tensor latents(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& eps,
                        torch::Tensor high = {}) const;
  // The DLow losses for a frozen CVAE on a batch (x [P, B, D], y [F, B, D]).
  // With a shard (distributed.h): this process's part of a global batch's loss, eps [L, B, 16]
  // and high [S - L, B K, 16] its slices of the global batch's noise (undefined: drawn here).
  // With `neighbours`: each input's neighbour futures are matched to their best sample as well
  // (the mean over its neighbours, 0 for an input with none), weighted by neighbour_weight times
  // reconstruction_weight.
  DlowLossTerms loss(Cvae& cvae, const torch::Tensor& x, const torch::Tensor& y,
                     const BatchShard* shard = nullptr, const torch::Tensor& eps = {},
                     const torch::Tensor& high = {}, const DlowNeighbours* neighbours = nullptr);

  const DlowOptions& options() const { return options_; }

 private:
  DlowOptions options_;
  CvaeOptions cvae_;
  torch::nn::GRU rnn_{nullptr};
  torch::nn::Sequential mlp_{nullptr};
  torch::nn::ModuleList heads_a_, heads_b_;
};
TORCH_MODULE(Dlow);

}  // namespace mojo::model
