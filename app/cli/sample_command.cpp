// `mojo sample MODEL.pt --dataset D.npz --window I --out FUTURES.npz`: K futures of a trained model
// for one history (no projection), with DLow or plain N(0, I) sampling; and `mojo model-info
// MODEL.pt [--spectrum D.npz]`: a model's metadata and its latent spectrum (mean |mu| per band).
//
// mojo sample's steps, in runSampleCommand's order: the numbers of the command line
// (readSampleNumbers), the model loaded and the options checked against it (sampleOptions),
// the window read from the dataset (readSampleWindow), the futures sampled, written
// (futuresFile) and summarised (printSampleSummary).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "app/cli/window_values.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/io/npz.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/motion/motion_dataset.h"
#include "model/sampler.h"
#include "model/sampling_option_tables.h"

namespace mojo::app {
namespace {

const CommandFailure fail{"sample"};
const CommandFailure failInfo{"model-info"};  // mojo model-info (also in this file)

CommandLine sampleCommandLine() {
  return CommandLine(
      "mojo sample [options] MODEL.pt --dataset D.npz --window I --out FUTURES.npz",
      "Samples K futures of a trained CVAE or DLow model for the history of a dataset\n"
      "window (its first past_frames frames), without projection. Writes futures\n"
      "(K, F, M, 3) for markers or (K, F, D) otherwise, history, ground_truth, names,\n"
      "the window's canonical transform, and prints Diversity, ADE and FDE (metres).",
      joinSpecs({{{"dataset", "D.npz", "a dataset made by mojo prepare", ""},
                  {"window", "I", "the window index", "0"}},
                 optionSpecs(model::sampleOptionTable()),
                 {{"out", "FILE", "the futures (npz, atomically)", ""}, forceOption()}}));
}

// The sampling options of the command line, typed (checked against the model by validate), and
// the window.
struct SampleRequest {
  model::SampleOptions options;
  long window = 0;
};

engine::Expected<SampleRequest> readSampleRequest(const CommandLine& cl) {
  SampleRequest r;
  MOJO_RETURN_IF_ERROR(applyOptions(cl, model::sampleOptionTable(), &r.options));
  auto w = cl.getInt("window");
  if (!w.ok()) return w.error();
  r.window = *w;
  return r;
}

// The dataset (made with the model's body, windows of the model's frames) and the values of
// window `w`: [T, D] in the model's representation.
int readSampleWindow(const CommandLine& cl, const model::Sampler& sampler, long w,
                     std::optional<engine::MotionDataset>* dataset, std::vector<float>* values) {
  const auto& info = sampler.info();
  auto d = engine::readMotionDataset(cl.get("dataset"));
  if (!d.ok()) return fail(d.error().message(), 1);
  if (auto st = sampler.checkCompatible(d->body_model_hash, ""); !st.ok())
    return fail(st.error().message(), 1);
  if (d->past_frames != info.past_frames || d->future_frames != info.future_frames)
    return fail("the dataset's windows are " + std::to_string(d->past_frames) + " + " +
                    std::to_string(d->future_frames) + " frames, the model's " +
                    std::to_string(info.past_frames) + " + " + std::to_string(info.future_frames),
                1);
  if (w < 0 || w >= d->numWindows())
    return fail("--window: the dataset has windows 0 to " + std::to_string(d->numWindows() - 1), 2);
  auto v = windowValues(*d, static_cast<int>(w), info);
  if (!v.ok()) return fail(v.error().message(), 1);
  *values = std::move(*v);
  dataset->emplace(std::move(*d));
  return 0;
}

// The file --help describes: futures [K, F, M, 3] for markers ([K, F, D] otherwise), history,
// ground_truth, marker names, the window's canonical transform, fps, the representation and
// size_scale (r of body-size normalisation; 1 without).
engine::NpzFile futuresFile(const model::ModelInfo& info, const engine::MotionDataset& d, long w,
                            const std::vector<float>& futures, const std::vector<float>& history,
                            const std::vector<float>& truth, int samples, double size_scale) {
  const std::int64_t K = samples, P = info.past_frames, F = info.future_frames, D = info.dims;
  const bool markers = info.representation == info.layout;
  engine::NpzFile npz;
  if (markers) {
    const std::int64_t M = D / 3;
    npz.set("futures", engine::makeNpyArray(futures, {K, F, M, 3}));
    npz.set("history", engine::makeNpyArray(history, {P, M, 3}));
    npz.set("ground_truth", engine::makeNpyArray(truth, {F, M, 3}));
    npz.set("marker_names", engine::makeNpyStrings(info.marker_names));
  } else {
    npz.set("futures", engine::makeNpyArray(futures, {K, F, D}));
    npz.set("history", engine::makeNpyArray(history, {P, D}));
    npz.set("ground_truth", engine::makeNpyArray(truth, {F, D}));
  }
  std::vector<double> rot(d.canonical_rotation.begin() + 9 * w,
                          d.canonical_rotation.begin() + 9 * w + 9);  // [3, 3]
  std::vector<double> org(d.canonical_origin.begin() + 3 * w,
                          d.canonical_origin.begin() + 3 * w + 3);  // [3] metres
  npz.set("canonical_rotation", engine::makeNpyArray(rot, {3, 3}));
  npz.set("canonical_origin", engine::makeNpyArray(org, {3}));
  npz.set("fps", engine::makeNpyArray(std::vector<double>{info.fps}, {}));
  npz.set("representation", engine::makeNpyString(info.representation));
  npz.set("size_scale", engine::makeNpyArray(std::vector<double>{size_scale}, {}));
  return npz;
}

// The model, the window, the time taken and the metrics against the recorded future.
void printSampleSummary(const CommandLine& cl, const model::ModelInfo& info,
                        const model::SampleOptions& o, const engine::MotionDataset& d, long w,
                        double ms, const engine::SampleSetMetrics& m) {
  std::printf(
      "%s (%s %s, %s): %d futures of %d frames for window %ld (%s) in %.1f ms, %s\n",
      cl.positional()[0].c_str(), info.kind.c_str(), info.variant.c_str(),
      info.representation.c_str(), o.samples, info.future_frames, w,
      d.clips[d.window_clip[w]].path.c_str(), ms,
      o.dlow && info.dlow_bands > 0
          ? ("DLow on " + std::to_string(o.bands < 0 ? info.dlow_bands : o.bands) + " bands")
                .c_str()
          : "N(0, I) on every band");
  std::printf(
      "  against the recorded future: diversity %.3f, ADE %.3f, FDE %.3f (metres, whole-frame "
      "norms)\n",
      m.diversity, m.ade, m.fde);
}

}  // namespace

int runSampleCommand(const std::vector<std::string>& args) {
  CommandLine cl = sampleCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1 || !cl.has("dataset") || !cl.has("out"))
    return fail("expected MODEL.pt, --dataset and --out (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  auto request = readSampleRequest(cl);
  if (!request.ok()) return fail(request.error().message(), 2);
  auto sampler = model::Sampler::load(cl.positional()[0]);
  if (!sampler.ok()) return fail(sampler.error().message(), 1);
  const auto& info = (*sampler)->info();
  const model::SampleOptions* o = &request->options;
  if (auto st = o->validate(info); !st.ok()) return fail(st.error().message(), 2);
  const long w = request->window;
  std::optional<engine::MotionDataset> d;
  std::vector<float> values;  // [T, D]
  if (int rc = readSampleWindow(cl, **sampler, w, &d, &values)) return rc;

  const int P = info.past_frames, F = info.future_frames, D = info.dims;
  std::vector<float> history(values.begin(), values.begin() + P * D);  // [P, D]
  std::vector<float> truth(values.begin() + P * D, values.end());      // [F, D]
  const auto start = std::chrono::steady_clock::now();
  auto set = (*sampler)->sample(history, *o);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (!set.ok()) return fail(set.error().message(), 1);
  auto m = engine::sampleSetMetrics(set->futures.data(), truth.data(), o->samples, F, D);
  if (auto st = futuresFile(info, *d, w, set->futures, history, truth, o->samples, set->size_scale)
                    .write(cl.get("out"), true);
      !st.ok())
    return fail(st.error().message(), 1);
  printSampleSummary(cl, info, *o, *d, w, ms, m);
  if (info.size_reference > 0)
    std::printf("  body size: the network saw the history scaled by %.3f (%s)\n", set->size_scale,
                o->normalize_size ? "normalised to the training bodies" : "normalisation off");
  if (info.size_trained_normalized && !o->normalize_size)
    std::fprintf(stderr,
                 "warning: %s was trained on bodies of one size (%.3f m); without normalisation "
                 "the network sees a size it was never trained on\n",
                 cl.positional()[0].c_str(), info.size_reference);
  std::printf("wrote %s\n", cl.get("out").c_str());
  return 0;
}

namespace {

int diagnoseModel(const model::Sampler& sampler, const CommandLine& cl) {
  const auto& info = sampler.info();
  auto samples = cl.getDouble("samples"), max_windows = cl.getDouble("max-windows"),
       seed = cl.getDouble("seed");
  if (!samples.ok() || *samples < 1 || *samples > 1000 || *samples != std::floor(*samples))
    return failInfo("--samples: expected a whole number 1 to 1000", 2);
  if (!max_windows.ok() || *max_windows < 0 || *max_windows != std::floor(*max_windows))
    return failInfo("--max-windows: expected a whole number >= 0", 2);
  if (!seed.ok() || *seed < 0 || *seed > 1e15 || *seed != std::floor(*seed))
    return failInfo("--seed: expected a whole number >= 0", 2);
  auto d = engine::readMotionDataset(cl.get("diagnose"));
  if (!d.ok()) return failInfo(d.error().message(), 1);
  const int split = d->splitIndex(cl.get("split"));
  if (split < 0) return failInfo("--split: no split '" + cl.get("split") + "'", 2);
  std::vector<int> ids;
  for (int w = 0; w < d->numWindows(); ++w)
    if (d->window_split[w] == split && !d->window_mirrored[w]) ids.push_back(w);
  if (ids.empty()) return failInfo("the split holds no windows", 1);
  const std::size_t keep = *max_windows > 0 ? static_cast<std::size_t>(*max_windows) : ids.size();
  if (keep < ids.size()) {
    std::vector<int> spread;
    for (std::size_t i = 0; i < keep; ++i) spread.push_back(ids[i * ids.size() / keep]);
    ids = spread;
  }
  std::vector<float> all;
  for (int w : ids) {
    auto v = windowValues(*d, w, info);
    if (!v.ok()) return failInfo(v.error().message(), 1);
    all.insert(all.end(), v->begin(), v->end());
  }
  auto r = sampler.diagnose(all, static_cast<int>(ids.size()), static_cast<int>(*samples),
                            static_cast<unsigned long>(*seed));
  if (!r.ok()) return failInfo(r.error().message(), 1);
  std::printf("  diagnosis over %d %s windows (K = %d prior samples, whole-frame norms, m):\n",
              r->windows, cl.get("split").c_str(), r->samples);
  if (sampler.info().size_trained_normalized)
    std::printf(
        "  (trained on size-normalised windows: every window scaled to the %.3f m reference "
        "body, as in training; errors and speeds are of the scaled bodies)\n",
        sampler.info().size_reference);
  std::printf("    reconstruction from the encoder's mean latents  ADE %.3f  FDE %.3f\n",
              r->posterior_ade, r->posterior_fde);
  std::printf("    best of K prior samples  ADE %.3f  FDE %.3f  diversity %.2f\n", r->prior_ade,
              r->prior_fde, r->prior_diversity);
  std::printf("    zero velocity            ADE %.3f  FDE %.3f\n", r->zero_velocity_ade,
              r->zero_velocity_fde);
  std::printf("    KL per band (mean per latent dim):");
  for (std::size_t b = 0; b < r->kl_per_band.size(); ++b)
    std::printf("%s %.3f", b % 15 == 0 ? "\n     " : "", r->kl_per_band[b]);
  std::printf("\n    centroid speed, m/s: last observed 1/3 s %.3f; per future second:\n",
              r->history_speed);
  auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("      %-26s", name);
    for (double x : v) std::printf(" %.3f", x);
    std::printf("\n");
  };
  row("recording", r->recorded_speed);
  row("reconstruction (mean z)", r->posterior_speed);
  row("prior samples", r->prior_speed);
  row("zero latents (prior mean)", r->zero_latent_speed);
  return 0;
}

}  // namespace

int runModelInfoCommand(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo model-info [options] MODEL.pt",
      "Prints a trained model's metadata; with --spectrum, the mean |mu| per latent band\n"
      "of its CVAE encoder over a dataset split (the paper's appendix: information\n"
      "concentrates in the low bands).",
      {{"spectrum", "D.npz", "dataset for the latent spectrum", ""},
       {"diagnose", "D.npz",
        "dataset to diagnose the CVAE on: KL per band, reconstruction from the encoder's\n"
        "latents vs best of K prior samples vs zero velocity, and the futures' speeds",
        ""},
       {"split", "SPLIT", "the dataset's split", "validation"},
       {"samples", "K", "prior samples per window (--diagnose)", "50"},
       {"max-windows", "N", "at most this many windows, spread evenly (--diagnose; 0 = all)", "0"},
       {"seed", "S", "seed of the prior samples (--diagnose)", "0"}});
  if (auto st = cl.parse(args); !st.ok()) return failInfo(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().size() != 1) return failInfo("expected MODEL.pt (see --help)", 2);
  auto sampler = model::Sampler::load(cl.positional()[0]);
  if (!sampler.ok()) return failInfo(sampler.error().message(), 1);
  const auto& info = (*sampler)->info();
  auto meta = nlohmann::json::parse(info.meta_json);
  std::printf("%s: %s, variant %s, representation %s (D = %d), %d + %d frames at %g fps, body %s\n",
              cl.positional()[0].c_str(), info.kind.c_str(), info.variant.c_str(),
              info.representation.c_str(), info.dims, info.past_frames, info.future_frames,
              info.fps, info.body_model_hash.c_str());
  if (info.dlow_bands > 0)
    std::printf("  DLow: L = %d bands, K = %d\n", info.dlow_bands, info.dlow_samples);
  if (info.size_reference > 0)
    std::printf("  body size reference %.4f m (histories scaled to it%s; docs/method.md)\n",
                info.size_reference, info.size_trained_normalized ? ", as in training" : "");
  std::printf("  trained %d epochs, %ld steps on %s\n", meta.value("epoch", 0),
              meta.value("step", 0L), meta["data"].value("dataset", "").c_str());
  if (meta.contains("validation"))
    std::printf(
        "  validation: %s\n",
        meta["validation"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  if (cl.has("diagnose")) return diagnoseModel(**sampler, cl);
  if (!cl.has("spectrum")) return 0;
  auto d = engine::readMotionDataset(cl.get("spectrum"));
  if (!d.ok()) return failInfo(d.error().message(), 1);
  const int split = d->splitIndex(cl.get("split"));
  if (split < 0) return failInfo("--split: no split '" + cl.get("split") + "'", 2);
  std::vector<float> all;
  int n = 0;
  for (int w = 0; w < d->numWindows(); ++w) {
    if (d->window_split[w] != split || d->window_mirrored[w]) continue;
    auto v = windowValues(*d, w, info);
    if (!v.ok()) return failInfo(v.error().message(), 1);
    all.insert(all.end(), v->begin(), v->end());
    ++n;
  }
  if (n == 0) return failInfo("the split holds no windows", 1);
  auto spectrum = (*sampler)->latentSpectrum(all, n);
  if (!spectrum.ok()) return failInfo(spectrum.error().message(), 1);
  std::printf("  latent spectrum over %d %s windows (mean |mu| per band, band k = %.3f k Hz):\n   ",
              n, cl.get("split").c_str(), info.fps / (2.0 * info.future_frames));
  for (std::size_t b = 0; b < spectrum->size(); ++b)
    std::printf(" %s%.3f", b % 15 == 0 && b ? "\n    " : "", (*spectrum)[b]);
  std::printf("\n");
  return 0;
}

}  // namespace mojo::app
