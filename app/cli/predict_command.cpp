// `mojo predict`: K futures with recursive projection (model/predictor.h) for the history of a
// clip at a frame, or of a dataset window; writes a prediction file (docs/prediction.md) and
// prints timings, fitting residuals and the metrics against the recorded future.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/fit/clip_windows.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/file_io.h"
#include "engine/io/npz.h"
#include "engine/io/temp_file.h"
#include "engine/metrics/body_deformation.h"
#include "engine/metrics/prediction_metrics.h"
#include "engine/util/assets.h"
#include "model/predictor.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

std::atomic<bool> g_cancel{false};
extern "C" void onPredictInterrupt(int) { g_cancel.store(true); }

const CommandFailure fail{"predict"};

}  // namespace

int runPredictCommand(const std::vector<std::string>& args) {
  CommandLine cl(
      "mojo predict [options] (CLIP --frame N | --dataset D.npz --window I) --out PRED.npz",
      "Predicts K futures of 45 frames with MOJO and recursive projection: the body shape is\n"
      "estimated from the 15 observed frames, the body is fitted to every sample's markers after\n"
      "every decoder step and its markers are fed back. A CLIP is retargeted onto the body\n"
      "first (as mojo prepare does); the history is its 15 frames before --frame (15 fps).",
      {{"model", "MODEL.pt", "a trained marker model (CVAE or DLow)",
        std::string(MOJO_ASSETS_DIR) + "/models/dlow_cmu41.pt"},
       {"body", "BODY.npz",
        "the body model it was trained with (default: the shipped body whose hash the model\n"
        "records)",
        ""},
       {"frame", "N", "first predicted frame of the clip (at 15 fps; N >= 15)", ""},
       {"dataset", "D.npz", "take the history from a dataset window instead", ""},
       {"window", "I", "the dataset window", "0"},
       {"samples", "K", "number of futures", "50"},
       {"bands", "L", "DLow bands (-1: the model's; 0: N(0, I))", "-1"},
       {"no-dlow", "", "sample every band from N(0, I)", ""},
       {"projection", "on|off", "recursive projection", "on"},
       {"seed", "S", "random seed", "0"},
       {"threads", "N", "fitting threads (0 = all cores)", "0"},
       {"prior", "PRIOR.json",
        "the projection's learned pose prior ('none': isotropic; default: the body's\n"
        "assets/prior/<body>_pose_prior.json, isotropic if there is none)",
        ""},
       {"prior-weight", "W", "weight of the learned prior (Mahalanobis^2 against m^2)", "1e-3"},
       {"limit-weight", "W", "weight of the learned joint limits", "0.1"},
       {"units", "UNIT", "length unit of the clip (see mojo info)", "auto"},
       {"source-fps", "FPS", "the clip's true frame rate, overriding the file (mojo info --fps)",
        ""},
       {"out", "FILE", "the prediction (npz, atomically)", ""},
       forceOption()});
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (!cl.has("out")) return fail("--out PRED.npz is required (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  const bool from_dataset = cl.has("dataset");
  if (from_dataset == (cl.positional().size() == 1))
    return fail("give either a CLIP with --frame, or --dataset with --window", 2);
  if (!from_dataset && !cl.has("frame")) return fail("a CLIP needs --frame N", 2);
  model::PredictOptions o;
  auto k = cl.getInt("samples"), l = cl.getInt("bands"), seed = cl.getInt("seed"),
       threads = cl.getInt("threads");
  if (!k.ok() || !l.ok() || !seed.ok() || *seed < 0 || !threads.ok())
    return fail("--samples, --bands, --seed and --threads take whole numbers", 2);
  o.samples = static_cast<int>(*k), o.bands = static_cast<int>(*l), o.seed = *seed;
  o.threads = static_cast<int>(*threads), o.dlow = !cl.has("no-dlow");
  const std::string proj = cl.get("projection");
  if (proj != "on" && proj != "off") return fail("--projection: expected on or off", 2);
  o.projection = proj == "on";

  auto meta_probe = model::Sampler::load(cl.get("model"));
  if (!meta_probe.ok()) return fail(meta_probe.error().message(), 1);
  auto body_path = engine::bodyFor(cl.get("body"), (*meta_probe)->info().body_model_hash);
  if (!body_path.ok()) return fail(cl.get("model") + ": " + body_path.error().message(), 1);
  std::string prior_path = cl.get("prior");
  if (prior_path.empty()) {
    prior_path = engine::posePriorPath(*body_path);
    if (!std::ifstream(prior_path).good()) prior_path = "none";
  }
  engine::PosePrior prior;
  if (prior_path != "none") {
    auto loaded = engine::loadPosePrior(prior_path);
    if (!loaded.ok()) return fail(loaded.error().message(), 1);
    prior = std::move(*loaded);
    auto pw = cl.getDouble("prior-weight"), lw = cl.getDouble("limit-weight");
    if (!pw.ok() || !lw.ok() || *pw < 0 || *lw < 0)
      return fail("--prior-weight and --limit-weight take numbers >= 0", 2);
    o.fit.pose_prior = &prior;
    o.fit.learned_prior_weight = *pw;
    o.fit.joint_limit_weight = *lw;
  }
  auto body_bytes = engine::readFile(*body_path);
  if (!body_bytes.ok()) return fail(body_bytes.error().message(), 1);
  const std::string body_hash = engine::fnv1a64Hex(*body_bytes);
  auto body = engine::loadBodyModel(*body_path);
  if (!body.ok()) return fail(body.error().message(), 1);
  auto layout_found = model::modelLayoutName(cl.get("model"));
  if (!layout_found.ok()) return fail(layout_found.error().message(), 2);
  const std::string layout_name = *layout_found;
  auto layout = engine::loadMarkerLayout(engine::markerLayoutPath(*body_path, layout_name));
  if (!layout.ok()) return fail(layout.error().message(), 1);
  auto predictor = model::Predictor::load(cl.get("model"), *body, body_hash, *layout);
  if (!predictor.ok()) return fail(predictor.error().message(), 1);
  const auto& info = (*predictor)->info();
  if (auto st = o.validate(info); !st.ok()) return fail(st.error().message(), 2);
  if (o.fit.pose_prior && !prior.body_model.empty() && prior.body_model != body_hash)
    return fail(prior_path + ": learned for another body model (" + prior.body_model + ")", 1);

  // The window: from the dataset, or the clip prepared in memory (every start frame).
  engine::MotionDataset d;
  int window = 0;
  std::string source;
  if (from_dataset) {
    auto read = engine::readMotionDataset(cl.get("dataset"));
    if (!read.ok()) return fail(read.error().message(), 1);
    d = std::move(*read);
    auto w = cl.getInt("window");
    if (!w.ok() || *w < 0 || *w >= d.numWindows())
      return fail("--window: the dataset has windows 0 to " + std::to_string(d.numWindows() - 1),
                  2);
    window = static_cast<int>(*w);
    source =
        d.clips[d.window_clip[window]].path + " (dataset window " + std::to_string(window) + ")";
    if (!d.body_model_hash.empty() && d.body_model_hash != body_hash)
      return fail("the dataset was made with another body model (" + d.body_model_hash + ")", 1);
  } else {
    auto frame = cl.getInt("frame");
    if (!frame.ok() || *frame < info.past_frames)
      return fail("--frame: expected a frame >= " + std::to_string(info.past_frames), 2);
    engine::ClipWindowsInputs in;
    in.model = &*body;
    in.model_path = *body_path;
    in.model_hash = body_hash;
    in.layouts = {&*layout};
    engine::PrepareOptions po;
    po.fps = info.fps;
    po.past_frames = info.past_frames;
    po.future_frames = info.future_frames;
    po.units = cl.get("units");
    if (cl.has("source-fps")) {
      auto f = cl.getDouble("source-fps");
      if (!f.ok() || !(*f >= 1 && *f <= 10000)) return fail("--source-fps: expected 1 to 10000", 2);
      po.source_fps = *f;
    }
    if (auto st = po.validate(); !st.ok()) return fail(st.error().message(), 2);
    auto prepared = engine::prepareClipWindows(cl.positional()[0], in, po);
    if (!prepared.ok()) return fail(prepared.error().message(), 1);
    d = std::move(*prepared);
    window = engine::windowStartingPredictionAt(d, static_cast<int>(*frame));
    if (window < 0)
      return fail("--frame " + std::to_string(*frame) + ": the clip has " +
                      std::to_string(d.clips[0].frames) + " frames at " +
                      std::to_string(int(info.fps)) + " fps; a prediction needs frames " +
                      std::to_string(info.past_frames) + " to " +
                      std::to_string(d.clips[0].frames - info.future_frames),
                  2);
    source = cl.positional()[0] + " frame " + std::to_string(*frame);
  }
  const int li = d.layoutIndex(layout_name);
  if (li < 0) return fail("the dataset has no " + layout_name + " markers", 1);
  const int T = d.windowFrames(), P = info.past_frames, F = info.future_frames, M = layout->size();
  // The dataset's windows and markers must be the model's (a shorter window would be read past
  // its end).
  if (d.past_frames != P || d.future_frames != F)
    return fail(cl.get("dataset") + ": windows of " + std::to_string(d.past_frames) + " + " +
                    std::to_string(d.future_frames) + " frames; the model needs " +
                    std::to_string(P) + " + " + std::to_string(F),
                1);
  if (static_cast<int>(d.layouts[li].markers.size()) != M)
    return fail("the dataset's " + layout_name + " layout has " +
                    std::to_string(d.layouts[li].markers.size()) + " markers; the model's has " +
                    std::to_string(M),
                1);
  if (std::abs(d.fps - info.fps) > 1e-6)
    return fail("the dataset is at " + std::to_string(d.fps) + " fps; the model at " +
                    std::to_string(info.fps),
                1);
  const float* wv = d.markers[li].data() + static_cast<std::size_t>(window) * T * M * 3;
  std::vector<float> history(wv, wv + P * M * 3), truth(wv + P * M * 3, wv + T * M * 3);

  std::signal(SIGINT, onPredictInterrupt);
  const auto start = std::chrono::steady_clock::now();
  auto result = (*predictor)->predict(history, o, {}, &g_cancel);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  engine::installTempFileCleanup();
  if (!result.ok()) return fail(result.error().message(), g_cancel.load() ? 130 : 1);
  const auto& r = **result;
  const std::int64_t K = r.samples;
  engine::NpzFile npz;
  nlohmann::json meta = {{"format", "mojo-prediction"},
                         {"version", 1},
                         {"model", cl.get("model")},
                         {"body_model", *body_path},
                         {"body_model_hash", body_hash},
                         {"layout", layout_name},
                         {"source", source},
                         {"samples", K},
                         {"bands", !o.dlow       ? 0
                                   : o.bands < 0 ? info.dlow_bands
                                                 : o.bands},
                         {"dlow", o.dlow},
                         {"projection", o.projection},
                         {"seed", o.seed},
                         {"fps", info.fps},
                         {"seconds",
                          {{"total", seconds},
                           {"shape", r.seconds_shape},
                           {"network", r.seconds_network},
                           {"fitting", r.seconds_fitting}}},
                         {"sample_errors", r.sample_errors}};
  npz.set("meta", engine::makeNpyString(
                      meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
  npz.set("markers", engine::makeNpyArray(r.marker_positions, {K, F, M, 3}));
  npz.set("history", engine::makeNpyArray(history, {P, M, 3}));
  npz.set("ground_truth", engine::makeNpyArray(truth, {F, M, 3}));
  npz.set("marker_names", engine::makeNpyStrings(layout->names));
  std::vector<double> rot(d.canonical_rotation.begin() + 9 * window,
                          d.canonical_rotation.begin() + 9 * window + 9);
  std::vector<double> org(d.canonical_origin.begin() + 3 * window,
                          d.canonical_origin.begin() + 3 * window + 3);
  npz.set("canonical_rotation", engine::makeNpyArray(rot, {3, 3}));
  npz.set("canonical_origin", engine::makeNpyArray(org, {3}));
  if (o.projection) {
    npz.set("raw_markers", engine::makeNpyArray(r.raw_markers, {K, F, M, 3}));
    npz.set("joints", engine::makeNpyArray(r.joint_positions, {K, F, 22, 3}));
    npz.set("poses", engine::makeNpyArray(r.poses, {K, F, 3L * r.body_joints}));
    npz.set("trans", engine::makeNpyArray(r.translations, {K, F, 3}));
    npz.set("betas", engine::makeNpyArray(r.betas, {static_cast<std::int64_t>(r.betas.size())}));
    npz.set("residuals", engine::makeNpyArray(r.residuals, {K, F}));
    npz.set("history_poses", engine::makeNpyArray(r.history_poses, {P, 3L * r.body_joints}));
    npz.set("history_trans", engine::makeNpyArray(r.history_translations, {P, 3}));
  }
  if (auto st = npz.write(cl.get("out"), true); !st.ok()) return fail(st.error().message(), 1);

  auto m = engine::sampleSetMetrics(r.marker_positions.data(), truth.data(), r.samples, F, M * 3);
  std::printf(
      "%s: %d futures of %d frames, %s, projection %s, in %.2f s (shape %.2f s, network %.2f s,"
      " fitting %.2f s)\n",
      source.c_str(), r.samples, F, o.dlow && info.dlow_bands > 0 ? "DLow" : "N(0, I)",
      o.projection ? "on" : "off", seconds, r.seconds_shape, r.seconds_network, r.seconds_fitting);
  std::printf("  against the recorded future: diversity %.3f, ADE %.3f, FDE %.3f (metres)\n",
              m.diversity, m.ade, m.fde);
  auto groups = engine::deformationGroups(layout->names);
  if (groups.ok()) {
    double def[3] = {0, 0, 0};
    for (int s = 0; s < r.samples; ++s) {
      std::vector<std::vector<Eigen::Vector3d>> frames(F);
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
  if (o.projection) {
    double sum = 0, worst = 0;
    for (float e : r.residuals) sum += e, worst = std::max(worst, double(e));
    int failed = 0;
    for (const auto& e : r.sample_errors) failed += !e.empty();
    std::printf(
        "  projection: history fit %.1f mm RMSE; per step mean %.1f mm, worst %.1f mm; %d "
        "sample(s) failed\n",
        1e3 * r.history_fit_rmse, 1e3 * sum / std::max<std::size_t>(1, r.residuals.size()),
        1e3 * worst, failed);
  }
  std::printf("wrote %s\n", cl.get("out").c_str());
  return 0;
}

}  // namespace mojo::app
