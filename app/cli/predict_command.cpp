// `mojo predict`: K futures with recursive projection (model/predictor.h) for the history of a
// clip at a frame, or of a dataset window; writes a prediction file (docs/prediction.md) and
// prints timings, fitting residuals and the metrics against the recorded future.
//
// The steps, in runPredictCommand's order: the command line checked (checkRequest,
// readPredictOptions), the model, its body and the projection's prior loaded (loadSetup), the
// window taken from a dataset or a clip (datasetWindow, clipWindow, takeHistory), the
// prediction run (predictWindow), the file written (predictionFile) and the summary printed
// (printPredictionSummary). Each step returns 0 to go on, or the exit code once `fail` has
// reported why.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/fit/clip_windows.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/file_io.h"
#include "engine/io/npz.h"
#include "engine/io/temp_file.h"
#include "engine/metrics/body_deformation.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/util/assets.h"
#include "engine/util/fit_option_tables.h"
#include "model/prediction_file.h"
#include "model/prediction_kit.h"
#include "model/sampling_option_tables.h"

namespace mojo::app {
namespace {

std::atomic<bool> g_cancel{false};
extern "C" void onPredictInterrupt(int) { g_cancel.store(true); }

const CommandFailure fail{"predict"};

// The options of the structs that own them: the prediction's, the projection fit's weights (with
// a learned prior: `mojo predict`'s weight, not MarkerFitOptions' own) and how a clip is read.
const std::vector<std::string> kPredictFlags = {"samples",  "bands",          "dlow", "projection",
                                                "contacts", "normalize_size", "seed", "threads"};
const std::vector<std::string> kFitFlags = {"learned_prior_weight", "joint_limit_weight"};
const std::vector<std::string> kClipFlags = {"units", "source_fps"};

engine::MarkerFitOptions predictFitDefaults() {
  engine::MarkerFitOptions fit = model::PredictOptions().fit;
  fit.learned_prior_weight = engine::kLearnedPriorWeight;
  return fit;
}

CommandLine predictCommandLine() {
  return CommandLine(
      "mojo predict [options] (CLIP --frame N | --dataset D.npz --window I) --out PRED.npz",
      "Predicts K futures of 45 frames with MOJO and recursive projection: the body shape is\n"
      "estimated from the 15 observed frames, the body is fitted to every sample's markers after\n"
      "every decoder step and its markers are fed back. A CLIP is retargeted onto the body\n"
      "first (as mojo prepare does); the history is its 15 frames before --frame (15 fps).",
      joinSpecs({{{"model", "MODEL.pt", "a trained marker model (CVAE or DLow)",
                   engine::defaultModelPath()},
                  {"body", "BODY.npz",
                   "the body model it was trained with (default: the shipped body whose hash the "
                   "model\nrecords)",
                   ""},
                  {"frame", "N|end",
                   "first predicted frame of the clip (at 15 fps; 15 to the clip's frame count;\n"
                   "'end': after the clip's last frame)",
                   ""},
                  {"dataset", "D.npz", "take the history from a dataset window instead", ""},
                  {"window", "I", "the dataset window", "0"}},
                 optionSpecs(model::predictOptionTable(), kPredictFlags),
                 {{"prior", "PRIOR.json",
                   "the projection's learned pose prior ('none': isotropic; default: the body's\n"
                   "assets/prior/<body>_pose_prior.json, isotropic if there is none)",
                   ""}},
                 optionSpecs(engine::markerFitOptionTable(), kFitFlags, predictFitDefaults()),
                 optionSpecs(engine::prepareOptionTable(), kClipFlags),
                 {{"out", "FILE", "the prediction (npz, atomically)", ""}, forceOption()}}));
}

// The model, its body, layout and the projection's prior, loaded (model/prediction_kit.h), and
// the options checked against the model. options.fit.pose_prior points at kit.prior: a
// PredictSetup stays where it was made (no copy, no move).
struct PredictSetup {
  PredictSetup() = default;
  PredictSetup(const PredictSetup&) = delete;
  PredictSetup& operator=(const PredictSetup&) = delete;

  model::PredictOptions options;
  model::PredictionKit kit;
};

// The kit of --model, --body and --prior, the prior's weights of the command line and the
// options checked against the model.
int loadSetup(const CommandLine& cl, PredictSetup& s) {
  // An unreadable model file fails (1); a model without a marker layout (a joints model) is
  // the wrong kind of model for this command: a usage error (2).
  if (auto info = model::readModelInfo(cl.get("model")); !info.ok())
    return fail(info.error().message(), 1);
  if (auto layout = model::modelLayoutName(cl.get("model")); !layout.ok())
    return fail(layout.error().message(), 2);
  if (auto st =
          model::PredictionKit::load({cl.get("model"), cl.get("body"), cl.get("prior")}, &s.kit);
      !st.ok())
    return fail(st.error().message(), 1);
  if (s.kit.has_prior) {
    s.options.fit.learned_prior_weight = engine::kLearnedPriorWeight;
    if (auto st = applyOptions(cl, engine::markerFitOptionTable(), &s.options.fit, kFitFlags);
        !st.ok())
      return fail(st.error().message(), 2);
    s.options.fit.pose_prior = &s.kit.prior;
  }
  if (auto st = s.options.validate(s.kit.info()); !st.ok()) return fail(st.error().message(), 2);
  return 0;
}

// One window to predict from: the dataset it belongs to (read from a file, or the clip
// prepared in memory), its index and a human description of where it comes from.
struct PredictWindow {
  engine::MotionDataset d;
  int window = 0;
  std::string source;          // "clip.bvh frame 40", "clip.bvh (dataset window 3)"
  std::vector<float> history;  // [P, M, 3] markers, the window's canonical frame, metres
  std::vector<float> truth;    // [F, M, 3] the recorded future, same frame
  int recorded = 0;            // frames of `truth` the clip recorded (the rest hold its last)
};

// What is asked: an output that may be written, and a clip with --frame or a dataset window.
int checkRequest(const CommandLine& cl) {
  if (!cl.has("out")) return fail("--out PRED.npz is required (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  const bool from_dataset = cl.has("dataset");
  if (from_dataset == (cl.positional().size() == 1))
    return fail("give either a CLIP with --frame, or --dataset with --window", 2);
  if (!from_dataset && !cl.has("frame")) return fail("a CLIP needs --frame N (or --frame end)", 2);
  return 0;
}

// --samples, --bands, --seed, --threads, --no-dlow and --projection into `o` (checked against
// the model by PredictOptions::validate).
int readPredictOptions(const CommandLine& cl, model::PredictOptions* o) {
  if (auto st = applyOptions(cl, model::predictOptionTable(), o, kPredictFlags); !st.ok())
    return fail(st.error().message(), 2);
  return 0;
}

// Window --window of the dataset --dataset, which must have been made with the same body.
int datasetWindow(const CommandLine& cl, const PredictSetup& s, PredictWindow* w) {
  auto read = engine::readMotionDataset(cl.get("dataset"));
  if (!read.ok()) return fail(read.error().message(), 1);
  w->d = std::move(*read);
  auto index = cl.getInt("window");
  if (!index.ok() || *index < 0 || *index >= w->d.numWindows())
    return fail("--window: the dataset has windows 0 to " + std::to_string(w->d.numWindows() - 1),
                2);
  w->window = static_cast<int>(*index);
  w->source = w->d.clips[w->d.window_clip[w->window]].path + " (dataset window " +
              std::to_string(w->window) + ")";
  if (!w->d.body_model_hash.empty() && w->d.body_model_hash != s.kit.body_hash)
    return fail("the dataset was made with another body model (" + w->d.body_model_hash + ")", 1);
  return 0;
}

// The clip retargeted onto the body in memory (every start frame, as mojo prepare does), and
// the window whose prediction starts at --frame (15 fps).
int clipWindow(const CommandLine& cl, const PredictSetup& s, PredictWindow* w) {
  const auto& info = s.kit.info();
  const bool at_end = cl.get("frame") == "end";
  auto frame = at_end ? engine::Expected<long>(info.past_frames) : cl.getInt("frame");
  if (!frame.ok() || *frame < info.past_frames)
    return fail("--frame: expected 'end' or a frame >= " + std::to_string(info.past_frames) +
                    " (one second of history at 15 fps), not '" + cl.get("frame") + "'",
                2);
  engine::ClipWindowsInputs in;
  in.model = &s.kit.body;
  in.model_path = s.kit.body_path;
  in.model_hash = s.kit.body_hash;
  in.layouts = {&s.kit.layout};
  engine::PrepareOptions po;
  po.fps = info.fps;
  po.past_frames = info.past_frames;
  po.future_frames = info.future_frames;
  if (auto st = applyOptions(cl, engine::prepareOptionTable(), &po, kClipFlags); !st.ok())
    return fail(st.error().message(), 2);
  if (auto st = po.validate(); !st.ok()) return fail(st.error().message(), 2);
  auto prepared = engine::prepareClipWindows(cl.positional()[0], in, po);
  if (!prepared.ok()) return fail(prepared.error().message(), 1);
  w->d = std::move(*prepared);
  const int frames = w->d.clips[0].frames;
  const int first = at_end ? frames : static_cast<int>(*frame);
  w->window = engine::windowStartingPredictionAt(w->d, first);
  if (w->window < 0)
    return fail(
        "--frame " + cl.get("frame") + ": the clip has " + std::to_string(frames) + " frames at " +
            std::to_string(int(info.fps)) + " fps; a prediction starts at frame " +
            std::to_string(info.past_frames) + " to " + std::to_string(frames) + " ('end')" +
            (first <= frames ? " (the window at that frame has a glitch in its history)" : ""),
        2);
  w->source = cl.positional()[0] + " frame " + std::to_string(first);
  return 0;
}

// The window's markers split into history and truth, once its frames, markers and frame rate
// are checked to be the model's (a shorter window would be read past its end).
int takeHistory(const CommandLine& cl, const PredictSetup& s, PredictWindow* w) {
  const auto& info = s.kit.info();
  const engine::MotionDataset& d = w->d;
  const int li = d.layoutIndex(s.kit.layout.name);
  if (li < 0) return fail("the dataset has no " + s.kit.layout.name + " markers", 1);
  const int T = d.windowFrames(), P = info.past_frames, F = info.future_frames,
            M = s.kit.layout.size();
  if (d.past_frames != P || d.future_frames != F)
    return fail(cl.get("dataset") + ": windows of " + std::to_string(d.past_frames) + " + " +
                    std::to_string(d.future_frames) + " frames; the model needs " +
                    std::to_string(P) + " + " + std::to_string(F),
                1);
  if (static_cast<int>(d.layouts[li].markers.size()) != M)
    return fail("the dataset's " + s.kit.layout.name + " layout has " +
                    std::to_string(d.layouts[li].markers.size()) + " markers; the model's has " +
                    std::to_string(M),
                1);
  if (std::abs(d.fps - info.fps) > 1e-6)
    return fail("the dataset is at " + std::to_string(d.fps) + " fps; the model at " +
                    std::to_string(info.fps),
                1);
  const float* wv = d.markers[li].data() + static_cast<std::size_t>(w->window) * T * M * 3;
  w->history.assign(wv, wv + P * M * 3);
  w->truth.assign(wv + P * M * 3, wv + T * M * 3);
  w->recorded = engine::recordedFutureFrames(d, w->window);
  return 0;
}

// The prediction, cancelled by SIGINT (exit 130); `seconds` its wall time.
int predictWindow(const PredictSetup& s, const PredictWindow& w,
                  std::shared_ptr<const model::PredictionResult>* result, double* seconds) {
  std::signal(SIGINT, onPredictInterrupt);
  const auto start = std::chrono::steady_clock::now();
  auto r = s.kit.predictor->predict(w.history, s.options, {}, &g_cancel);
  *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  engine::installTempFileCleanup();
  if (!r.ok()) return fail(r.error().message(), g_cancel.load() ? 130 : 1);
  *result = std::move(*r);
  return 0;
}

// The prediction file of docs/prediction.md: its metadata, the markers, the history and the
// truth, the window's canonical frame and, with projection, the fitted bodies.
// The prediction file (model/prediction_file.h) of this run.
engine::NpzFile predictionFile(const CommandLine& cl, const PredictSetup& s, const PredictWindow& w,
                               const model::PredictionResult& r, double seconds) {
  model::PredictionSource source;
  source.model_path = cl.get("model");
  source.body_path = s.kit.body_path, source.body_hash = s.kit.body_hash;
  source.layout_name = s.kit.layout.name;
  source.description = w.source;
  source.history = w.history;
  source.truth.assign(w.truth.begin(), w.truth.begin() + static_cast<std::size_t>(w.recorded) * 3 *
                                                             s.kit.layout.size());
  const auto& rotations = w.d.canonical_rotation;  // [N, 3, 3]
  const auto& origins = w.d.canonical_origin;      // [N, 3] metres
  source.canonical_rotation.assign(rotations.begin() + 9 * w.window,
                                   rotations.begin() + 9 * w.window + 9);
  source.canonical_origin.assign(origins.begin() + 3 * w.window,
                                 origins.begin() + 3 * w.window + 3);
  source.seconds_total = seconds;
  return model::predictionNpz(r, s.kit.info(), s.kit.layout, source);
}

// The body deformation of the futures' markers (engine/metrics/body_deformation.h), the mean
// over the samples, in mm; nothing when the layout lacks the groups' markers.
void printBodyDeformation(const model::PredictionResult& r, int F,
                          const engine::MarkerLayout& layout) {
  auto groups = engine::deformationGroups(layout.names);
  if (!groups.ok()) return;
  const int M = layout.size();
  double def[3] = {0, 0, 0};  // metres: head, upper torso, lower torso
  for (int s = 0; s < r.samples; ++s) {
    std::vector<std::vector<Eigen::Vector3d>> frames(F);  // [F][M]
    for (int t = 0; t < F; ++t)
      for (int q = 0; q < M; ++q) {
        const float* v =
            r.marker_positions.data() + ((static_cast<std::size_t>(s) * F + t) * M + q) * 3;
        frames[t].emplace_back(v[0], v[1], v[2]);
      }
    auto b = engine::bodyDeformation(frames, *groups);
    def[0] += b.head, def[1] += b.upper_torso, def[2] += b.lower_torso;
  }
  std::printf("  body deformation (mm, head / upper / lower torso): %.1f / %.1f / %.1f\n",
              1e3 * def[0] / r.samples, 1e3 * def[1] / r.samples, 1e3 * def[2] / r.samples);
}

// Diversity, ADE and FDE against the frames of the future the clip recorded (FDE at the last of
// them), or that there is none.
void printAgainstRecorded(const model::PredictionResult& r, const PredictWindow& w, int F, int M) {
  if (w.recorded == 0) {
    std::printf("  no recorded future (the history ends on the clip's last frame)\n");
    return;
  }
  // The first `recorded` frames of every sample, contiguous.
  const std::size_t frame = static_cast<std::size_t>(M) * 3;
  std::vector<float> predicted(static_cast<std::size_t>(r.samples) * w.recorded * frame);
  for (int k = 0; k < r.samples; ++k)
    std::copy_n(r.marker_positions.data() + static_cast<std::size_t>(k) * F * frame,
                w.recorded * frame,
                predicted.data() + static_cast<std::size_t>(k) * w.recorded * frame);
  auto m = engine::sampleSetMetrics(predicted.data(), w.truth.data(), r.samples, w.recorded, M * 3);
  if (w.recorded < F)
    std::printf(
        "  against the %d recorded frames of the future (of %d): diversity %.3f, ADE %.3f, "
        "FDE %.3f at frame %d (metres)\n",
        w.recorded, F, m.diversity, m.ade, m.fde, w.recorded);
  else
    std::printf("  against the recorded future: diversity %.3f, ADE %.3f, FDE %.3f (metres)\n",
                m.diversity, m.ade, m.fde);
}

// Timings, the metrics against the recorded future, the body deformation and, with
// projection, the fitting residuals.
void printPredictionSummary(const PredictSetup& s, const PredictWindow& w,
                            const model::PredictionResult& r, double seconds) {
  const auto& info = s.kit.info();
  const model::PredictOptions& o = s.options;
  const int F = info.future_frames, M = s.kit.layout.size();
  std::printf(
      "%s: %d futures of %d frames, %s, projection %s, in %.2f s (shape %.2f s, network %.2f s,"
      " fitting %.2f s)\n",
      w.source.c_str(), r.samples, F, o.dlow && info.dlow_bands > 0 ? "DLow" : "N(0, I)",
      o.projection ? "on" : "off", seconds, r.seconds_shape, r.seconds_network, r.seconds_fitting);
  printAgainstRecorded(r, w, F, M);
  if (info.size_reference > 0)
    std::printf("  body size: the network saw the history scaled by %.3f (%s)\n", r.size_scale,
                o.normalize_size ? "normalised to the training bodies" : "normalisation off");
  if (info.size_trained_normalized && !o.normalize_size)
    std::fprintf(stderr,
                 "warning: the model was trained on bodies of one size (%.3f m); without "
                 "normalisation the network sees a size it was never trained on\n",
                 info.size_reference);
  printBodyDeformation(r, F, s.kit.layout);
  if (o.projection) {
    double sum = 0, worst = 0;  // metres
    for (float e : r.residuals) sum += e, worst = std::max(worst, double(e));
    int failed = 0;
    for (const auto& e : r.sample_errors) failed += !e.empty();
    std::printf(
        "  projection: history fit %.1f mm RMSE; per step mean %.1f mm, worst %.1f mm; %d "
        "sample(s) failed\n",
        1e3 * r.history_fit_rmse, 1e3 * sum / std::max<std::size_t>(1, r.residuals.size()),
        1e3 * worst, failed);
  }
}

}  // namespace

int runPredictCommand(const std::vector<std::string>& args) {
  CommandLine cl = predictCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (int rc = checkRequest(cl)) return rc;
  PredictSetup setup;
  if (int rc = readPredictOptions(cl, &setup.options)) return rc;
  if (int rc = loadSetup(cl, setup)) return rc;

  PredictWindow w;
  if (int rc = cl.has("dataset") ? datasetWindow(cl, setup, &w) : clipWindow(cl, setup, &w))
    return rc;
  if (int rc = takeHistory(cl, setup, &w)) return rc;

  std::shared_ptr<const model::PredictionResult> result;
  double seconds = 0;
  if (int rc = predictWindow(setup, w, &result, &seconds)) return rc;
  if (auto st = predictionFile(cl, setup, w, *result, seconds).write(cl.get("out"), true); !st.ok())
    return fail(st.error().message(), 1);
  printPredictionSummary(setup, w, *result, seconds);
  std::printf("wrote %s\n", cl.get("out").c_str());
  return 0;
}

}  // namespace mojo::app
