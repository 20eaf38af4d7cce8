#include "model/loaded_model.h"

#include <nlohmann/json.hpp>

#include "model/checkpoint.h"

namespace mojo::model {

using engine::Error;

engine::Expected<LoadedModel> loadTrainedModel(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readModelMeta(path));
  auto meta = nlohmann::json::parse(text, nullptr, false);
  if (meta.is_discarded() || meta.value("format", "") != "mojo-model")
    return Error(path + ": not a MOJO model file");
  if (meta.value("version", 0) != 1)
    return Error(path + ": model file version " +
                 meta.value("version", nlohmann::json())
                     .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                 " is not supported (expected 1)");
  LoadedModel lm;
  ModelInfo& info = lm.info;
  info.path = path;
  info.meta_json = text;
  try {
    info.kind = meta.at("kind").get<std::string>();
    info.representation = meta.at("representation").get<std::string>();
    info.layout = meta.value("layout", "");
    info.marker_names = meta.value("marker_names", std::vector<std::string>{});
    info.body_model_hash = meta.value("body_model_hash", "");
    info.fps = meta.value("fps", 15.0);
    info.past_frames = meta.at("past_frames").get<int>();
    info.future_frames = meta.at("future_frames").get<int>();
  } catch (const std::exception& e) {
    return Error(path + ": malformed model metadata: " + e.what());
  }
  MOJO_ASSIGN_OR_RETURN(CvaeOptions cvae,
                        CvaeOptions::fromJson(meta["cvae"].dump(
                            -1, ' ', false, nlohmann::json::error_handler_t::replace)));
  // The metadata must agree with itself: the network's frames and widths are the model's.
  if (cvae.past_frames != info.past_frames || cvae.future_frames != info.future_frames)
    return Error(path + ": metadata disagrees: past/future frames " +
                 std::to_string(info.past_frames) + " + " + std::to_string(info.future_frames) +
                 ", the network's " + std::to_string(cvae.past_frames) + " + " +
                 std::to_string(cvae.future_frames));
  if (!info.marker_names.empty() && info.representation.rfind("joints", 0) != 0 &&
      static_cast<int>(3 * info.marker_names.size()) != cvae.input_dims)
    return Error(path + ": metadata disagrees: " + std::to_string(info.marker_names.size()) +
                 " markers, the network reads " + std::to_string(cvae.input_dims) + " values");
  if (!(info.fps > 0 && info.fps <= 1000))
    return Error(path + ": metadata fps " + std::to_string(info.fps) + " (expected 0 to 1000)");
  info.variant = cvae.variant;
  info.dims = cvae.input_dims;
  info.latent_steps = cvae.latentSteps();
  info.latent_dims = cvae.latent_dims;
  lm.cvae = Cvae(cvae);
  if (info.kind == "cvae") {
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "model", lm.cvae.get()));
  } else if (info.kind == "dlow") {
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "cvae", lm.cvae.get()));
    MOJO_ASSIGN_OR_RETURN(DlowOptions d,
                          DlowOptions::fromJson(meta["dlow"].dump(
                              -1, ' ', false, nlohmann::json::error_handler_t::replace)));
    MOJO_RETURN_IF_ERROR(d.validate(cvae));
    lm.dlow = Dlow(d, cvae);
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "model", lm.dlow.get()));
    lm.dlow->eval();
    info.dlow_bands = d.bands;
    info.dlow_samples = d.samples;
  } else {
    return Error(path + ": unknown model kind '" + info.kind + "'");
  }
  lm.cvae->eval();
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
