// A trained model file loaded for inference (shared by the Sampler and the Predictor): its
// metadata, the CVAE, the DLow Q network when it has one, and the latents of K samples.
#pragma once

#include <torch/torch.h>

#include <memory>

#include "model/cvae.h"
#include "model/dlow.h"
#include "model/sampler.h"

namespace mojo::model {

struct LoadedModel {
  ModelInfo info;
  Cvae cvae{nullptr};
  Dlow dlow{nullptr};
  // The CVAE decoder's recurrence on Eigen (shared: immutable, used by concurrent batches).
  std::shared_ptr<const DecoderKernel> kernel;
};

engine::Expected<LoadedModel> loadTrainedModel(const std::string& path);

// Latents [S, K, L] of K samples for one history x1 [P, 1, D]: DLow on the lowest bands (unless
// options.dlow is false or bands is 0), N(0, I) elsewhere, from `gen`.
torch::Tensor drawLatents(LoadedModel& m, const torch::Tensor& x1, const SampleOptions& options,
                          at::Generator& gen);

}  // namespace mojo::model
