// A trained model file loaded for inference (shared by the Sampler and the Predictor): its
// metadata, the CVAE, the DLow Q network when it has one, and the latents of K samples.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <optional>

#include "model/body_size.h"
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
  // The points the body size is measured on (with info.size_reference > 0).
  std::optional<BodySizeMeasure> size_measure;
};

engine::Expected<LoadedModel> loadTrainedModel(const std::string& path);

// Writes the weights of the model file `path` to `out` (atomically, with the .json beside it)
// under the metadata `meta_json`, which must describe the same networks (`mojo calibrate-size`).
engine::Status rewriteModelMeta(const std::string& path, const std::string& out,
                                const std::string& meta_json);

// The names of a frame's points of the model's representation (joints first, then markers).
std::vector<std::string> sizePointNames(const ModelInfo& info);

// The scale r the network sees the history [P * D] at (model/body_size.h): reference / size, or
// 1 with `normalize` false or a model without a size reference.
engine::Expected<double> historySizeScale(const LoadedModel& m, const std::vector<float>& history,
                                          bool normalize);

// Latents [S, K, L] of K samples for one history x1 [P, 1, D]: DLow on the lowest bands (unless
// options.dlow is false or bands is 0), N(0, I) elsewhere, from `gen`.
torch::Tensor drawLatents(LoadedModel& m, const torch::Tensor& x1, const SampleOptions& options,
                          at::Generator& gen);

}  // namespace mojo::model
