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
