#include "model/loaded_model.h"

#include <nlohmann/json.hpp>

#include "engine/body/smpl_skeleton.h"
#include "engine/motion/representation.h"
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
  if (lm.info.size_reference > 0) {
    auto measure = bodySizeMeasure(sizePointNames(lm.info));
    if (!measure.ok()) return Error(path + ": size_reference: " + measure.error().message());
    if (3 * measure->points != lm.info.dims)
      return Error(path + ": size_reference: " + std::to_string(measure->points) +
                   " named points, the network reads " + std::to_string(lm.info.dims) + " values");
    lm.size_measure = std::move(*measure);
  }
  try {
    lm.kernel = std::make_shared<const DecoderKernel>(lm.cvae->kernelWeights());
  } catch (const std::exception& e) {
    return Error(path + ": " + e.what());
  }
  return lm;
}

engine::Status rewriteModelMeta(const std::string& path, const std::string& out,
                                const std::string& meta_json) {
  MOJO_ASSIGN_OR_RETURN(LoadedModel lm, loadTrainedModel(path));
  MOJO_ASSIGN_OR_RETURN(ModelMeta meta, parseModelMeta(meta_json, out));
  const bool same_dlow = meta.dlow.has_value() == static_cast<bool>(lm.dlow) &&
                         (!meta.dlow || meta.dlow->toJson() == lm.dlow->options().toJson());
  if (meta.info.kind != lm.info.kind || meta.cvae.toJson() != lm.cvae->options().toJson() ||
      !same_dlow || meta.info.representation != lm.info.representation ||
      meta.info.layout != lm.info.layout || meta.info.marker_names != lm.info.marker_names ||
      meta.info.body_model_hash != lm.info.body_model_hash)
    return Error(out + ": the new metadata describes another model than " + path);
  if (lm.dlow)
    return saveModelFile(out, meta_json, {{"model", lm.dlow.get()}, {"cvae", lm.cvae.get()}});
  return saveModelFile(out, meta_json, {{"model", lm.cvae.get()}});
}

std::vector<std::string> sizePointNames(const ModelInfo& info) {
  const auto r = engine::Representation::named(info.representation);
  std::vector<std::string> names;
  if (r.joints) names = engine::smplBodyJointNames();
  if (!r.jointsOnly())
    names.insert(names.end(), info.marker_names.begin(), info.marker_names.end());
  return names;
}

engine::Expected<double> historySizeScale(const LoadedModel& m, const std::vector<float>& history,
                                          bool normalize) {
  if (!normalize || !m.size_measure) return 1.0;
  auto size = m.size_measure->measure(history);
  if (!size.ok())
    return Error("the history's " + size.error().message() +
                 " (body-size normalisation; --normalize-size off skips it)");
  return sizeScale(m.info.size_reference, *size);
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
