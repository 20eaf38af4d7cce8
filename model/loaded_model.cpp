#include "model/loaded_model.h"

#include <nlohmann/json.hpp>

#include "model/checkpoint.h"
#include "model/model_meta.h"

namespace mojo::model {

using engine::Error;

engine::Expected<LoadedModel> loadTrainedModel(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readModelMeta(path));
  MOJO_ASSIGN_OR_RETURN(ModelMeta meta, parseModelMeta(text, path));
  LoadedModel lm;
  lm.info = meta.info;
  lm.cvae = Cvae(meta.cvae);
  if (!meta.dlow) {
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "model", lm.cvae.get()));
  } else {
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "cvae", lm.cvae.get()));
    lm.dlow = Dlow(*meta.dlow, meta.cvae);
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "model", lm.dlow.get()));
    lm.dlow->eval();
  }
  lm.cvae->eval();
  try {
    lm.kernel = std::make_shared<const DecoderKernel>(lm.cvae->kernelWeights());
  } catch (const std::exception& e) {
    return Error(path + ": " + e.what());
  }
  return lm;
}

torch::Tensor drawLatents(LoadedModel& m, const torch::Tensor& x1, const SampleOptions& o,
                          at::Generator& gen) {
  torch::NoGradGuard no_grad;
  const ModelInfo& info = m.info;
  const int K = o.samples;
  torch::Tensor z = torch::randn({info.latent_steps, K, info.latent_dims}, gen);
  if (o.dlow && m.dlow) {
    const int L = o.bands < 0 ? info.dlow_bands : o.bands;
    if (L > 0) {
      auto [a, b] = m.dlow->forward(x1);  // [Lq, 1, Kq, dims]
      const auto eps = torch::randn({L, 1, 1, info.latent_dims}, gen);
      const auto low =
          torch::exp(0.5 * a.slice(0, 0, L).slice(2, 0, K)) * eps + b.slice(0, 0, L).slice(2, 0, K);
      z.slice(0, 0, L).copy_(low.reshape({L, K, info.latent_dims}));
    }
  }
  return z;
}

}  // namespace mojo::model
