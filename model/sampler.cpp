#include "model/sampler.h"

#include <torch/torch.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "model/body_size.h"
#include "model/checkpoint.h"
#include "model/cvae.h"
#include "model/dlow.h"
#include "model/loaded_model.h"
#include "model/sampling_option_tables.h"

namespace mojo::model {

using engine::Error;

struct Sampler::Impl : LoadedModel {};

Sampler::Sampler() : impl_(std::make_unique<Impl>()) {}
Sampler::~Sampler() = default;
const ModelInfo& Sampler::info() const { return impl_->info; }

engine::Status SampleOptions::validate(const ModelInfo& info) const {
  MOJO_RETURN_IF_ERROR(sampleOptionTable().checkRanges(*this));
  if (bands > info.latent_steps)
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
  // The network sees the history at its training body size (body_size.h).
  MOJO_ASSIGN_OR_RETURN(const double r, historySizeScale(*impl_, history, o.normalize_size));
  torch::NoGradGuard no_grad;
  auto gen = at::detail::createCPUGenerator(o.seed);
  auto x1 =
      torch::from_blob(const_cast<float*>(history.data()), {P, 1, D}, torch::kFloat32).clone();
  if (r != 1.0) x1.mul_(static_cast<float>(r));
  auto& cvae = impl_->cvae;
  // The history is the same for all K samples: encode it once.
  const auto h1 = cvae->encodePast(x1);
  const auto h = h1.expand({K, -1}).contiguous();
  const torch::Tensor z = drawLatents(*impl_, x1, o, gen);
  // The recurrence on the Eigen kernel (the same numbers as cvae->decodeFast).
  const auto before = x1[P > 1 ? P - 2 : P - 1].expand({K, D}).contiguous();
  auto batch = cvae->startKernel(*impl_->kernel, h, z, before);
  const auto y0 = x1[P - 1].expand({K, D}).contiguous();
  std::vector<float> y(static_cast<std::size_t>(F) * K * D);  // [F, K, D]
  batch.run(y0.data_ptr<float>(), y.data());
  if (r != 1.0)
    for (float& v : y) v = static_cast<float>(v / r);
  SampleSet out;
  out.samples = K, out.frames = F, out.dims = D;
  out.size_scale = r;
  out.futures.resize(y.size());  // [K, F, D]
  for (int i = 0; i < F; ++i)
    for (int k = 0; k < K; ++k)
      std::copy_n(y.data() + (static_cast<std::size_t>(i) * K + k) * D, D,
                  out.futures.data() + (static_cast<std::size_t>(k) * F + i) * D);
  return out;
}

namespace {

// The windows [n, T, D] as the network was trained on them: a model trained on size-normalised
// windows (TrainConfig::normalize_size) sees each scaled to its reference (body_size.h); others
// see them as they are.
engine::Expected<std::vector<float>> trainingSizes(const LoadedModel& m,
                                                   const std::vector<float>& windows, int n) {
  std::vector<float> out = windows;
  if (!m.info.size_trained_normalized || !m.size_measure) return out;
  const int P = m.info.past_frames, T = P + m.info.future_frames;
  auto r =
      normalizeWindowSizes(*m.size_measure, m.info.size_reference, out.data(), out.size(), n, T, P);
  if (!r.ok()) return r.error();
  return out;
}

}  // namespace

engine::Expected<std::vector<double>> Sampler::latentSpectrum(const std::vector<float>& windows,
                                                              int n) const {
  const ModelInfo& info = impl_->info;
  const int T = info.past_frames + info.future_frames, D = info.dims;
  if (n < 1 || static_cast<long>(windows.size()) != static_cast<long>(n) * T * D)
    return Error("latent spectrum: windows must be [n, past + future, D]");
  MOJO_ASSIGN_OR_RETURN(const std::vector<float> own, trainingSizes(*impl_, windows, n));
  torch::NoGradGuard no_grad;
  auto w = torch::from_blob(const_cast<float*>(own.data()), {n, T, D}, torch::kFloat32);
  auto x = w.slice(1, 0, info.past_frames).permute({1, 0, 2}).contiguous();
  auto y = w.slice(1, info.past_frames, T).permute({1, 0, 2}).contiguous();
  auto [mu, logvar] = impl_->cvae->encodeFuture(impl_->cvae->encodePast(x), y);
  auto m = mu.abs().mean(std::vector<int64_t>{1, 2});  // [S]
  std::vector<double> out(m.size(0));
  for (int64_t i = 0; i < m.size(0); ++i) out[i] = m[i].item<double>();
  return out;
}

namespace {

// Horizontal centroid of every frame: [T, B, D] -> [T, B, 2].
torch::Tensor horizontalCentroid(const torch::Tensor& y) {
  const auto pts = y.view({y.size(0), y.size(1), -1, 3});
  return pts.mean(2).slice(2, 0, 2);
}

// Mean centroid speed (m/s) per future second: y [F, B, D], y_last [B, D] the last observed.
std::vector<double> speedPerSecond(const torch::Tensor& y, const torch::Tensor& y_last,
                                   double fps) {
  const auto c = horizontalCentroid(torch::cat({y_last.unsqueeze(0), y}, 0));  // [F + 1, B, 2]
  const auto step = (c.slice(0, 1) - c.slice(0, 0, -1)).norm(2, 2) * fps;      // [F, B]
  std::vector<double> out;
  const int per = std::max(1, static_cast<int>(std::lround(fps)));
  for (int64_t lo = 0; lo < step.size(0); lo += per)
    out.push_back(
        step.slice(0, lo, std::min<int64_t>(step.size(0), lo + per)).mean().item<double>());
  return out;
}

// ADE and FDE (whole-frame norms) of each of K candidates against the truth: pred [F, B, K, D],
// gt [F, B, D] -> best-of-K ADE and FDE summed over B.
std::pair<double, double> bestOfK(const torch::Tensor& pred, const torch::Tensor& gt) {
  const auto err = (pred - gt.unsqueeze(2)).norm(2, 3);  // [F, B, K]
  const auto ade = std::get<0>(err.mean(0).min(1));      // [B]
  const auto fde = std::get<0>(err[err.size(0) - 1].min(1));
  return {ade.sum().item<double>(), fde.sum().item<double>()};
}

}  // namespace

engine::Expected<ModelDiagnosis> Sampler::diagnose(const std::vector<float>& windows, int n,
                                                   int samples, unsigned long seed) const {
  const ModelInfo& info = impl_->info;
  const int P = info.past_frames, F = info.future_frames, T = P + F, D = info.dims, K = samples;
  if (n < 1 || static_cast<long>(windows.size()) != static_cast<long>(n) * T * D)
    return Error("diagnose: windows must be [n, past + future, D]");
  if (K < 1 || K > 1000) return Error("diagnose: samples must be 1 to 1000");
  MOJO_ASSIGN_OR_RETURN(const std::vector<float> own, trainingSizes(*impl_, windows, n));
  torch::NoGradGuard no_grad;
  torch::manual_seed(seed);
  auto& cvae = impl_->cvae;
  auto all = torch::from_blob(const_cast<float*>(own.data()), {n, T, D}, torch::kFloat32);
  ModelDiagnosis d;
  d.windows = n, d.samples = K;
  std::vector<double> kl, rs, ps, qs, zs;
  double hist_speed = 0;
  for (int lo = 0; lo < n; lo += 16) {
    const int B = std::min(n, lo + 16) - lo;
    auto w = all.slice(0, lo, lo + B);
    auto x = w.slice(1, 0, P).permute({1, 0, 2}).contiguous();  // [P, B, D]
    auto y = w.slice(1, P, T).permute({1, 0, 2}).contiguous();  // [F, B, D]
    const auto h = cvae->encodePast(x);
    auto [mu, logvar] = cvae->encodeFuture(h, y);  // [S, B, L]
    const auto band_kl = (0.5 * (-1 - logvar + mu.pow(2) + logvar.exp())).mean(2).sum(1);  // [S]
    if (kl.empty()) kl.assign(band_kl.size(0), 0.0);
    for (int64_t b = 0; b < band_kl.size(0); ++b) kl[b] += band_kl[b].item<double>();
    const auto rec = cvae->decodeFast(x, h, mu);  // [F, B, D]
    auto [pa, pf] = bestOfK(rec.unsqueeze(2), y);
    d.posterior_ade += pa, d.posterior_fde += pf;
    const auto last = x[P - 1];
    auto [za, zf] = bestOfK(last.unsqueeze(0).expand({F, -1, -1}).unsqueeze(2), y);
    d.zero_velocity_ade += za, d.zero_velocity_fde += zf;
    // K prior samples of each history.
    const auto xk = x.unsqueeze(2).expand({-1, -1, K, -1}).reshape({P, B * K, D});
    const auto hk = h.unsqueeze(1).expand({-1, K, -1}).reshape({B * K, -1});
    const auto z = torch::randn({info.latent_steps, B * K, info.latent_dims});
    const auto pred = cvae->decodeFast(xk, hk, z);  // [F, B K, D]
    const auto pk = pred.view({F, B, K, D});
    auto [qa, qf] = bestOfK(pk, y);
    d.prior_ade += qa, d.prior_fde += qf;
    const auto flat = pk.permute({1, 2, 0, 3}).reshape({B, K, F * D});
    if (K > 1) {
      const auto dist = torch::cdist(flat, flat);  // [B, K, K]
      d.prior_diversity += dist.sum().item<double>() / (K * (K - 1.0));
    }
    auto add = [](std::vector<double>* acc, const std::vector<double>& v, double weight) {
      if (acc->empty()) acc->assign(v.size(), 0.0);
      for (std::size_t i = 0; i < v.size(); ++i) (*acc)[i] += weight * v[i];
    };
    add(&rs, speedPerSecond(y, last, info.fps), B);
    add(&ps, speedPerSecond(rec, last, info.fps), B);
    add(&qs, speedPerSecond(pred, xk[P - 1], info.fps), B);
    add(&zs, speedPerSecond(cvae->decodeFast(x, h, torch::zeros_like(mu)), last, info.fps), B);
    const auto hc = horizontalCentroid(x.slice(0, P - 6));
    hist_speed +=
        ((hc.slice(0, 1) - hc.slice(0, 0, -1)).norm(2, 2).mean(0) * info.fps).sum().item<double>();
  }
  for (double& v : kl) v /= n;
  d.kl_per_band = kl;
  for (double* v : {&d.posterior_ade, &d.posterior_fde, &d.prior_ade, &d.prior_fde,
                    &d.prior_diversity, &d.zero_velocity_ade, &d.zero_velocity_fde})
    *v /= n;
  for (auto* v : {&rs, &ps, &qs, &zs})
    for (double& x : *v) x /= n;
  d.recorded_speed = rs, d.posterior_speed = ps, d.prior_speed = qs, d.zero_latent_speed = zs;
  d.history_speed = hist_speed / n;
  return d;
}

}  // namespace mojo::model
