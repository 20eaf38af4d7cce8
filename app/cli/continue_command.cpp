// `mojo continue`: a take without the Studio (docs/studio.md, "Make a take"): a clip up to
// --from (or a take file) continued by --seconds of futures, each predicted from the end of the
// last one kept and chosen by --pick (model/take_builder.h); written as a take file
// (engine/export/take_file.h) that `mojo export` and the Studio read.
//
// The steps, in runContinueCommand's order: the command line checked (readRequest), the kit
// loaded (model, body, layout, prior), the take started from the clip or read (startTake), the
// futures chained (model::continueTake), the file written and the summary printed.
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/export/take_file.h"
#include "engine/fit/clip_windows.h"
#include "engine/io/file_io.h"
#include "engine/io/npz.h"
#include "engine/io/temp_file.h"
#include "engine/io/text_parser.h"
#include "engine/metrics/take_metrics.h"
#include "engine/motion/motion_dataset.h"
#include "engine/util/assets.h"
#include "engine/util/fit_option_tables.h"
#include "model/prediction_kit.h"
#include "model/sampling_option_tables.h"
#include "model/take_builder.h"

namespace mojo::app {
namespace {

std::atomic<bool> g_cancel{false};
extern "C" void onContinueInterrupt(int) { g_cancel.store(true); }

const CommandFailure fail{"continue"};

const std::vector<std::string> kPredictFlags = {"samples",        "bands", "dlow",   "contacts",
                                                "normalize_size", "seed",  "threads"};
const std::vector<std::string> kClipFlags = {"units", "source_fps"};

// The prediction defaults of a take: K = 10 per step (what a person compares at a seam).
model::PredictOptions continueDefaults() {
  model::PredictOptions o;
  o.samples = 10;
  return o;
}

CommandLine continueCommandLine() {
  return CommandLine(
      "mojo continue (CLIP [--from N|end] | TAKE.npz) --seconds S [--goal X,Z] [--pick RULE]\n"
      "              [--samples K] [--seed N] --out TAKE.npz",
      "Continues a clip past --from (default: its end) by S seconds of predicted futures: K\n"
      "futures are predicted from the last 15 frames, one is chosen by --pick and kept, and the\n"
      "next K are predicted from its end, starting from the kept body itself (no pop at the\n"
      "seam). Given a take file instead of a clip, continues the take. Writes a take file:\n"
      "joints, markers and bodies of every frame in the world (metres, Y up), the seams and how\n"
      "each future was chosen (mojo export TAKE.npz turns it into glTF or BVH).",
      joinSpecs(
          {{{"from", "N|end",
             "the take keeps the clip's frames before N (15 fps; >= 15) and continues there",
             "end"},
            {"seconds", "S", "seconds of futures to add (up to 3600)", ""},
            {"goal", "X,Z",
             "a place on the floor to walk to, world metres (the clip's X and Z, Y up)", ""},
            {"pick", "RULE",
             "steady (keeps the pace, of the more typical futures), typical (the future\n"
             "nearest all the others), goal (ends nearest the goal), random, first;\n"
             "default: goal with --goal, else steady",
             "auto"},
            {"keep", "N", "frames of each chosen future to keep (0: the whole future)", "0"},
            {"model", "MODEL.pt", "a trained marker model (CVAE or DLow)",
             engine::defaultModelPath()},
            {"body", "BODY.npz", "its body model (default: the shipped body it records)", ""},
            {"prior", "PRIOR.json", "the projection's pose prior (default: the body's; none)", ""}},
           optionSpecs(model::predictOptionTable(), kPredictFlags, continueDefaults()),
           optionSpecs(engine::prepareOptionTable(), kClipFlags),
           {{"out", "TAKE.npz", "the take file (npz, written atomically)", ""}, forceOption()}}));
}

// "X,Z" in metres.
engine::Status parseGoal(const std::string& text, model::ContinueOptions* o) {
  const auto comma = text.find(',');
  double x = 0, z = 0;
  if (comma == std::string::npos || !engine::parseDouble(text.substr(0, comma), &x) ||
      !engine::parseDouble(text.substr(comma + 1), &z))
    return engine::Error("--goal: expected two numbers X,Z (world metres), got \"" +
                         text.substr(0, 60) + "\"");
  o->has_goal = true, o->goal_x = x, o->goal_z = z;
  return engine::Status::Ok();
}

int readRequest(const CommandLine& cl, model::ContinueOptions* o) {
  if (cl.positional().size() != 1) return fail("expected one CLIP or TAKE.npz (see --help)", 2);
  if (!cl.has("out")) return fail("--out TAKE.npz is required", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  if (!cl.has("seconds")) return fail("--seconds S is required (seconds of futures to add)", 2);
  auto seconds = cl.getDouble("seconds");
  if (!seconds.ok()) return fail("--seconds: expected a number of seconds", 2);
  o->seconds = *seconds;
  auto keep = cl.getInt("keep");
  if (!keep.ok() || *keep < 0 || *keep > 100000) return fail("--keep: expected frames >= 0", 2);
  o->keep_frames = static_cast<int>(*keep);
  o->pick = cl.get("pick");
  if (cl.has("goal"))
    if (auto st = parseGoal(cl.get("goal"), o); !st.ok()) return fail(st.error().message(), 2);
  return 0;
}

// The take to continue: the clip's frames before --from (retargeted as mojo predict does), or
// the take file, checked to be of the kit's body and layout.
int startTake(const CommandLine& cl, const model::PredictionKit& kit, engine::Take* take,
              nlohmann::json* meta) {
  const std::string& input = cl.positional()[0];
  const auto& info = kit.info();
  const bool npz = input.size() > 4 && input.substr(input.size() - 4) == ".npz";
  if (npz && engine::isTakeFile(input)) {  // a clip is not read an extra time for it
    auto read = engine::readTake(input);
    if (!read.ok()) return fail(read.error().message(), 1);
    if (!read->body_model_hash.empty() && read->body_model_hash != kit.body_hash)
      return fail(input + ": a take of another body model (" + read->body_model_hash +
                      "); the model " + kit.model_path + " predicts bodies of " + kit.body_hash,
                  1);
    if (read->layout != kit.layout.name || read->marker_names != kit.layout.names)
      return fail(input + ": a take of the " + read->layout + " markers; the model predicts " +
                      kit.layout.name,
                  1);
    if (std::abs(read->fps - info.fps) > 1e-6)
      return fail(input + ": a take at " + std::to_string(read->fps) + " fps; the model's is " +
                      std::to_string(info.fps),
                  1);
    *take = std::move(*read);
    *meta = nlohmann::json::parse(take->meta_json, nullptr, false);
    if (!meta->is_object()) *meta = nlohmann::json::object();
    if (cl.has("from")) return fail("--from is for a clip; a take continues from its end", 2);
    return 0;
  }
  engine::ClipWindowsInputs in;
  in.model = &kit.body, in.model_path = kit.body_path, in.model_hash = kit.body_hash;
  in.layouts = {&kit.layout};
  engine::PrepareOptions po;
  po.fps = info.fps, po.past_frames = info.past_frames, po.future_frames = info.future_frames;
  if (auto st = applyOptions(cl, engine::prepareOptionTable(), &po, kClipFlags); !st.ok())
    return fail(st.error().message(), 2);
  if (auto st = po.validate(); !st.ok()) return fail(st.error().message(), 2);
  auto d = engine::prepareClipWindows(input, in, po);
  if (!d.ok()) return fail(d.error().message(), 1);
  const int frames = d->clips[0].frames;
  int from = frames;
  if (cl.get("from") != "end") {
    auto n = cl.getInt("from");
    if (!n.ok() || *n < info.past_frames || *n > frames)
      return fail("--from: expected end or a frame from " + std::to_string(info.past_frames) +
                      " to " + std::to_string(frames) + " (the clip's frames at 15 fps), not '" +
                      cl.get("from") + "'",
                  2);
    from = static_cast<int>(*n);
  }
  auto t = model::takeFromClip(*d, kit.body, 0, from);
  if (!t.ok()) return fail(input + ": " + t.error().message(), 1);
  *take = std::move(*t);
  *meta = {
      {"clip", input}, {"from", from}, {"clip_frames", frames}, {"steps", nlohmann::json::array()}};
  return 0;
}

// The take's record of how it was made: the model, the options and each kept future.
void recordSteps(const model::PredictionKit& kit, const model::PredictOptions& p,
                 const model::ContinueOptions& o, const std::vector<model::TakeStep>& steps,
                 nlohmann::json* meta) {
  (*meta)["model"] = kit.model_path;
  if (auto bytes = engine::readFile(kit.model_path); bytes.ok())
    (*meta)["model_hash"] = engine::fnv1a64Hex(*bytes);
  (*meta)["body_model"] = kit.body_path;
  (*meta)["prior"] = kit.prior_path;
  nlohmann::json options = {{"samples", p.samples},
                            {"bands", p.bands},
                            {"dlow", p.dlow},
                            {"contacts", p.contacts},
                            {"normalize_size", p.normalize_size},
                            {"seed", p.seed},
                            {"keep", o.keep_frames},
                            {"pick", o.pick}};
  if (o.has_goal) options["goal"] = {o.goal_x, o.goal_z};
  if (!meta->contains("continued") || !(*meta)["continued"].is_array())
    (*meta)["continued"] = nlohmann::json::array();
  (*meta)["continued"].push_back(options);
  if (!meta->contains("steps") || !(*meta)["steps"].is_array())
    (*meta)["steps"] = nlohmann::json::array();
  for (const auto& s : steps)
    (*meta)["steps"].push_back({{"seam", s.seam},
                                {"seed", s.seed},
                                {"sample", s.sample + 1},
                                {"samples", p.samples},
                                {"rule", model::pickRuleName(s.rule)},
                                {"score", s.score}});
}

// Per 5 s of the continuation: upright, travel, standing still, skating; and the seams.
void printTakeStats(const engine::Take& take) {
  auto stats = engine::takeStats(take);
  if (!stats.ok()) return;
  std::printf(
      "  per 5 s (head over the lower ankle: %.2f m in the clip): upright %%, travel m, "
      "still %%, skating %%\n",
      stats->source_head_height);
  for (const auto& s : stats->segments)
    std::printf("    %5.1f-%5.1f s: %5.1f  %5.2f  %5.1f  %5.1f\n",
                (s.first - take.source_frames) / take.fps,
                (s.first + s.frames - take.source_frames) / take.fps, 100 * s.upright, s.travel,
                100 * s.still, 100 * s.skating);
  double worst_step = 0, worst_accel = 0;
  for (double v : stats->seam_steps) worst_step = std::max(worst_step, v);
  for (double v : stats->seam_accels) worst_accel = std::max(worst_accel, v);
  std::printf(
      "  seams: largest marker step %.3f m (inside futures p99 %.3f), largest second "
      "difference %.3f m (p99 %.3f)\n",
      worst_step, stats->inside_step_p99, worst_accel, stats->inside_accel_p99);
}

}  // namespace

int runContinueCommand(const std::vector<std::string>& args) {
  CommandLine cl = continueCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  model::ContinueOptions options;
  if (int rc = readRequest(cl, &options)) return rc;
  model::PredictionKit kit;
  // An unreadable model file fails (1); a model without a marker layout (a joints model) is
  // the wrong kind of model for this command: a usage error (2).
  if (auto info = model::readModelInfo(cl.get("model")); !info.ok())
    return fail(info.error().message(), 1);
  if (auto layout = model::modelLayoutName(cl.get("model")); !layout.ok())
    return fail(layout.error().message(), 2);
  if (auto st =
          model::PredictionKit::load({cl.get("model"), cl.get("body"), cl.get("prior")}, &kit);
      !st.ok())
    return fail(st.error().message(), 1);
  model::PredictOptions predict = kit.predictOptions();
  predict.samples = continueDefaults().samples;
  if (auto st = applyOptions(cl, model::predictOptionTable(), &predict, kPredictFlags); !st.ok())
    return fail(st.error().message(), 2);
  if (auto st = predict.validate(kit.info()); !st.ok()) return fail(st.error().message(), 2);
  if (auto st = options.validate(kit.info().future_frames); !st.ok())
    return fail(st.error().message(), 2);
  engine::Take take;
  nlohmann::json meta;
  if (int rc = startTake(cl, kit, &take, &meta)) return rc;
  const int before = take.frames();
  std::signal(SIGINT, onContinueInterrupt);
  const auto t0 = std::chrono::steady_clock::now();
  auto steps =
      model::continueTake(*kit.predictor, kit.body, predict, options, &take, {}, &g_cancel);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  engine::installTempFileCleanup();
  if (!steps.ok()) return fail(steps.error().message(), g_cancel.load() ? 130 : 1);
  recordSteps(kit, predict, options, *steps, &meta);
  take.meta_json = meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (auto st = engine::writeTake(take, cl.get("out")); !st.ok())
    return fail(st.error().message(), 1);
  std::printf("%s: %d frames (%.1f s) after %d, %zu futures of K = %d (%s), in %.2f s\n",
              cl.positional()[0].c_str(), take.frames() - before,
              (take.frames() - before) / take.fps, before, steps->size(), predict.samples,
              model::pickRuleName(options.rule()), seconds);
  if (options.has_goal) {
    const float* pelvis = take.jointsAt(take.frames() - 1);
    std::printf("  goal (%.2f, %.2f): the pelvis ends %.2f m from it\n", options.goal_x,
                options.goal_z, std::hypot(pelvis[0] - options.goal_x, pelvis[2] - options.goal_z));
  }
  printTakeStats(take);
  std::printf("wrote %s: %d frames (%.1f s) at %g fps, %zu seams\n", cl.get("out").c_str(),
              take.frames(), take.frames() / take.fps, take.fps, take.seams.size());
  return 0;
}

}  // namespace mojo::app
