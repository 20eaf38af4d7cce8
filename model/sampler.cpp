#include "model/sampler.h"

#include <torch/torch.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "model/checkpoint.h"
#include "model/cvae.h"
#include "model/dlow.h"
#include "model/loaded_model.h"

namespace mojo::model {

using engine::Error;

struct Sampler::Impl : LoadedModel {};

Sampler::Sampler() : impl_(std::make_unique<Impl>()) {}
Sampler::~Sampler() = default;
const ModelInfo& Sampler::info() const { return impl_->info; }

engine::Status SampleOptions::validate(const ModelInfo& info) const {
  if (samples < 1 || samples > 10000) return Error("sample: samples (K) must be 1 to 10000");
  if (bands < -1 || bands > info.latent_steps)
    return Error("sample: bands (L) must be -1 (the model's) to " +
                 std::to_string(info.latent_steps));
  if (dlow && info.dlow_bands > 0) {
    if (samples > info.dlow_samples)
      return Error(
          "sample: the DLow model was trained for K = " + std::to_string(info.dlow_samples) +
          " samples; ask for at most that many (or --no-dlow)");
    if (bands > info.dlow_bands)
      return Error("sample: the DLow model drives " + std::to_string(info.dlow_bands) +
                   " bands; L = " + std::to_string(bands) + " is more");
  }
  return engine::Status::Ok();
}

engine::Expected<LoadedModel> loadTrainedModel(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(std::string text, readModelMeta(path));
  auto meta = nlohmann::json::parse(text, nullptr, false);
  if (meta.is_discarded() || meta.value("format", "") != "mojo-model")
    return Error(path + ": not a MOJO model file");
  if (meta.value("version", 0) != 1)
    return Error(path + ": model file version " + meta.value("version", nlohmann::json()).dump() +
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
  MOJO_ASSIGN_OR_RETURN(CvaeOptions cvae, CvaeOptions::fromJson(meta["cvae"].dump()));
  info.variant = cvae.variant;
  info.dims = cvae.input_dims;
  info.latent_steps = cvae.latentSteps();
  info.latent_dims = cvae.latent_dims;
  lm.cvae = Cvae(cvae);
  if (info.kind == "cvae") {
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "model", lm.cvae.get()));
  } else if (info.kind == "dlow") {
    MOJO_RETURN_IF_ERROR(loadModelWeights(path, "cvae", lm.cvae.get()));
    MOJO_ASSIGN_OR_RETURN(DlowOptions d, DlowOptions::fromJson(meta["dlow"].dump()));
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

engine::Expected<std::unique_ptr<Sampler>> Sampler::load(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(LoadedModel lm, loadTrainedModel(path));
  std::unique_ptr<Sampler> s(new Sampler());
  static_cast<LoadedModel&>(*s->impl_) = std::move(lm);
  return s;
}

engine::Status Sampler::checkCompatible(const std::string& body_hash,
                                        const std::string& layout) const {
  const ModelInfo& i = impl_->info;
  if (!body_hash.empty() && !i.body_model_hash.empty() && body_hash != i.body_model_hash)
    return Error(i.path + ": trained on another body model (hash " + i.body_model_hash +
                 ", this one is " + body_hash + ")");
  if (!layout.empty() && layout != i.layout)
    return Error(i.path + ": trained on the '" + i.layout + "' marker layout (representation " +
                 i.representation + "), not '" + layout + "'");
  return engine::Status::Ok();
}

engine::Expected<SampleSet> Sampler::sample(const std::vector<float>& history,
                                            const SampleOptions& o) const {
  const ModelInfo& info = impl_->info;
  MOJO_RETURN_IF_ERROR(o.validate(info));
  const int P = info.past_frames, F = info.future_frames, D = info.dims, K = o.samples;
  if (static_cast<int>(history.size()) != P * D)
    return Error("sample: the history holds " + std::to_string(history.size()) +
                 " values, expected " + std::to_string(P) + " frames x " + std::to_string(D));
  for (float v : history) {
    if (!std::isfinite(v)) return Error("sample: the history holds a non-finite value");
  }
  torch::NoGradGuard no_grad;
  auto gen = at::detail::createCPUGenerator(o.seed);
  auto x1 =
      torch::from_blob(const_cast<float*>(history.data()), {P, 1, D}, torch::kFloat32).clone();
  auto& cvae = impl_->cvae;
  // The history is the same for all K samples: encode it once.
  const auto h1 = cvae->encodePast(x1);
  const auto h = h1.expand({K, -1}).contiguous();
  const auto x = x1.expand({P, K, D}).contiguous();
  const torch::Tensor z = drawLatents(*impl_, x1, o, gen);
  const auto y = cvae->decodeFast(x, h, z);  // [F, K, D]
  SampleSet out;
  out.samples = K, out.frames = F, out.dims = D;
  auto t = y.permute({1, 0, 2}).contiguous();
  out.futures.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
  return out;
}

engine::Expected<std::vector<double>> Sampler::latentSpectrum(const std::vector<float>& windows,
                                                              int n) const {
  const ModelInfo& info = impl_->info;
  const int T = info.past_frames + info.future_frames, D = info.dims;
  if (n < 1 || static_cast<long>(windows.size()) != static_cast<long>(n) * T * D)
    return Error("latent spectrum: windows must be [n, past + future, D]");
  torch::NoGradGuard no_grad;
  auto w = torch::from_blob(const_cast<float*>(windows.data()), {n, T, D}, torch::kFloat32);
  auto x = w.slice(1, 0, info.past_frames).permute({1, 0, 2}).contiguous();
  auto y = w.slice(1, info.past_frames, T).permute({1, 0, 2}).contiguous();
  auto [mu, logvar] = impl_->cvae->encodeFuture(impl_->cvae->encodePast(x), y);
  auto m = mu.abs().mean(std::vector<int64_t>{1, 2});  // [S]
  std::vector<double> out(m.size(0));
  for (int64_t i = 0; i < m.size(0); ++i) out[i] = m[i].item<double>();
  return out;
}

}  // namespace mojo::model
