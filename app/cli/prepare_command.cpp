// `mojo prepare INPUT... --out DATASET.npz`: mocap clips -> the MOJO training dataset
// (engine/fit/dataset_builder.h; the file format in engine/motion/motion_dataset.h). Prints a
// progress bar on a terminal, a summary of the data used per split and per source folder
// (retargeting accuracy, statures, ground, smoothness, body deformation of the ground truth) and
// every skipped clip with its reason (app/cli/prepare_summary.h). Ctrl-C stops cleanly: nothing
// is written.
//
// The steps, in runPrepareCommand's order: the options read (readPrepareOptions, readSplit),
// the body, layouts and clips loaded (loadInputs), the plan printed (printPlan), the dataset
// made with a progress display (makeDataset, PrepareProgressPrinter), written (writeDataset)
// and summarised.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <optional>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "app/cli/prepare_summary.h"
#include "engine/body/body_model_file.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/dataset_builder.h"
#include "engine/io/file_io.h"
#include "engine/io/temp_file.h"
#include "engine/util/assets.h"
#include "engine/util/fit_option_tables.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void onInterrupt(int) {
  g_interrupted.store(true);
  engine::installTempFileCleanup();  // a second Ctrl-C ends the program at once
}

const CommandFailure fail{"prepare"};

std::vector<std::string> splitComma(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(',', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// The options of engine::PrepareOptions on the command line (engine/util/fit_option_tables.h;
// their ranges are PrepareOptions::validate's), in the order of the help.
const std::vector<std::string> kWindowFlags = {"fps",    "past_frames", "future_frames", "stride",
                                               "mirror", "sequences",   "shape_copies",  "threads"};
const std::vector<std::string> kClipFlags = {"units", "amass_model"};
const std::vector<std::string> kFilterFlags = {"max_marker_jump", "max_marker_accel", "ground",
                                               "shape_frames"};

CommandLine prepareCommandLine() {
  const engine::PrepareOptions defaults;
  const auto& table = engine::prepareOptionTable();
  return CommandLine(
      "mojo prepare [options] INPUT... --out DATASET.npz",
      "Turns motion capture into a MOJO dataset: every clip (files, folders, glob patterns,\n"
      "MANIFEST.csv lists) is retargeted onto the body model (one shape per skeleton), its\n"
      "markers and 22 joints resampled to --fps by the true frame rate, cut into windows of\n"
      "--past + --future frames, each in the canonical frame of its first frame. Splits by\n"
      "performer (default: ../shared/data/mocap/README.md). Bad clips are skipped with a\n"
      "reason. The file is written atomically; Ctrl-C stops without writing.",
      joinSpecs(
          {{{"out", "FILE", "the dataset (.npz, format in engine/motion/motion_dataset.h)", ""},
            forceOption(),
            {"model", "MODEL.npz", "body model", engine::defaultBodyPath()},
            {"layouts", "L1,L2",
             "marker layouts: names (the model's assets/markers/<model>_NAME.json) or files",
             "CMU41,SSM2_67"}},
           optionSpecs(table, kWindowFlags),
           {{"split-rules", "FILE.json", "split rules (see docs/dataset.md); default: by performer",
             ""},
            {"unmatched", "SPLIT",
             "split of clips no rule matches: train, validation, test, exclude", "train"}},
           optionSpecs(table, kClipFlags),
           {{"max-error-mm", "MM", "skip clips whose mean retargeting error exceeds this",
             defaultText(1e3 * defaults.max_mean_error)}},
           optionSpecs(table, kFilterFlags),
           {{"verbose", "", "list every skipped clip with its reason", ""}}}));
}

// The options of the preparation, each typed here and checked by PrepareOptions::validate
// (frames whole, lengths in metres).
engine::Expected<engine::PrepareOptions> readPrepareOptions(const CommandLine& cl) {
  engine::PrepareOptions options;
  for (const auto* flags : {&kWindowFlags, &kClipFlags, &kFilterFlags})
    MOJO_RETURN_IF_ERROR(applyOptions(cl, engine::prepareOptionTable(), &options, *flags));
  if (cl.has("max-error-mm")) {
    auto mm = cl.getDouble("max-error-mm");
    if (!mm.ok()) return mm.error();
    options.max_mean_error = *mm / 1e3;  // metres
  }
  if (auto st = options.validate(); !st.ok()) return st.error();
  return options;
}

// --split-rules, and --unmatched (the split of clips no rule matches).
engine::Status readSplit(const CommandLine& cl, engine::SplitRules* split) {
  if (cl.has("split-rules")) {
    auto rules = engine::SplitRules::load(cl.get("split-rules"));
    if (!rules.ok()) return rules.error();
    *split = *rules;
  }
  if (cl.has("unmatched") || !cl.has("split-rules")) {
    const std::string u = cl.get("unmatched");
    if (u != "train" && u != "validation" && u != "test" && u != "exclude")
      return engine::Error("--unmatched: expected train, validation, test or exclude");
    split->unmatched = u == "exclude" ? "" : u;
  }
  return {};
}

// What the preparation reads. `in` points at `model` and `layouts`: a PrepareSources stays
// where it was made.
struct PrepareSources {
  PrepareSources() = default;
  PrepareSources(const PrepareSources&) = delete;
  PrepareSources& operator=(const PrepareSources&) = delete;

  std::optional<engine::BodyModel> model;
  std::vector<engine::MarkerLayout> layouts;
  engine::PrepareInputs in;
};

// The body model (and its hash), the layouts of --layouts checked against it, and the clips of
// the inputs. Returns 0, or the exit code once `fail` has reported why.
int loadInputs(const CommandLine& cl, PrepareSources& src) {
  engine::PrepareInputs& in = src.in;
  in.model_path = cl.get("model");
  auto model_bytes = engine::readFile(in.model_path);
  if (!model_bytes.ok()) return fail(model_bytes.error().message());
  in.model_hash = engine::fnv1a64Hex(*model_bytes);
  auto model = engine::loadBodyModel(in.model_path);
  if (!model.ok()) return fail(model.error().message());
  src.model.emplace(std::move(*model));
  in.model = &*src.model;
  for (const auto& name : splitComma(cl.get("layouts"))) {
    auto layout = engine::loadMarkerLayout(engine::markerLayoutPath(cl.get("model"), name));
    if (!layout.ok()) return fail("--layouts: " + layout.error().message(), 2);
    if (auto st = layout->validateFor(*src.model); !st.ok()) return fail(st.error().message(), 2);
    src.layouts.push_back(*layout);
  }
  if (src.layouts.empty()) return fail("--layouts: at least one layout is needed", 2);
  for (const auto& l : src.layouts) in.layouts.push_back(&l);
  auto clips = engine::discoverClips(cl.positional());
  if (!clips.ok()) return fail(clips.error().message(), 2);
  if (clips->empty()) return fail("no motion files (.bvh, .amc, .npz, optionally .gz) found", 2);
  in.clips = *clips;
  return 0;
}

// The line saying what is about to be made.
void printPlan(const CommandLine& cl, const engine::PrepareInputs& in,
               const engine::PrepareOptions& options) {
  std::printf(
      "mojo prepare: %zu clip(s), body %s (fnv1a64 %s), layouts %s, %g fps, windows %d + %d,"
      " stride %d%s%s, split rules: %s\n",
      in.clips.size(), in.model_path.c_str(), in.model_hash.c_str(), cl.get("layouts").c_str(),
      options.fps, options.past_frames, options.future_frames, options.windowStride(),
      options.mirror ? ", mirrored copies" : "",
      options.shape_copies > 0
          ? (", " + std::to_string(options.shape_copies) + " shape copies of training clips")
                .c_str()
          : "",
      in.split.name.c_str());
  std::fflush(stdout);
}

// The progress of the preparation on stderr: a bar redrawn in place on a terminal, otherwise a
// line per stage and per quarter.
class PrepareProgressPrinter {
 public:
  explicit PrepareProgressPrinter(std::chrono::steady_clock::time_point start)
      : start_(start), tty_(isatty(fileno(stderr))) {}

  void operator()(const engine::PrepareProgress& p) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int percent = p.total > 0 ? 100 * p.done / p.total : 100;
    if (tty_) {
      const int width = 30, filled = width * percent / 100;
      std::fprintf(stderr, "\r  %-8s [%s%s] %4d/%-4d %3d%%  windows %d  skipped %d  %.0f s ",
                   p.stage.c_str(), std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), p.done, p.total, percent, p.windows,
                   p.skipped, elapsed);
      if (p.done == p.total) std::fprintf(stderr, "\n");
    } else if (p.stage != last_stage_ || percent / 25 != last_percent_ / 25 || p.done == p.total) {
      std::fprintf(stderr, "  %s %d/%d (%d%%), windows %d, skipped %d, %.0f s\n", p.stage.c_str(),
                   p.done, p.total, percent, p.windows, p.skipped, elapsed);
    }
    last_stage_ = p.stage;
    last_percent_ = percent;
  }

 private:
  std::chrono::steady_clock::time_point start_;
  bool tty_;
  std::string last_stage_;
  int last_percent_ = -1;
};

// The dataset, made (interruptible: exit 130) and stamped with the command line that made it;
// a dataset without windows is refused with every skipped clip listed.
int makeDataset(const std::vector<std::string>& args, const engine::PrepareInputs& in,
                const engine::PrepareOptions& options, std::chrono::steady_clock::time_point start,
                std::optional<engine::MotionDataset>* out) {
  PrepareProgressPrinter printer(start);
  auto progress = [&](const engine::PrepareProgress& p) { printer(p); };
  auto dataset = engine::prepareDataset(in, options, progress, &g_interrupted);
  if (g_interrupted.load()) return fail("interrupted: nothing written", 130);
  if (!dataset.ok()) return fail(dataset.error().message());
  dataset->created_by = "mojo prepare " + [&] {
    std::string s;
    for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
    return s;
  }();
  if (dataset->numWindows() == 0) {
    for (const auto& [path, reason] : dataset->skipped)
      std::fprintf(stderr, "  skipped %s: %s\n", path.c_str(), reason.c_str());
    return fail("no window could be made from the input: nothing written");
  }
  out->emplace(std::move(*dataset));
  return 0;
}

// The dataset written atomically to `path`. An interrupt seen only after the file was
// complete and renamed into place keeps it (exit 130).
int writeDataset(const engine::MotionDataset& d, const std::string& path) {
  if (auto st = engine::writeMotionDataset(d, path); !st.ok()) return fail(st.error().message());
  if (g_interrupted.load()) {
    std::printf("interrupted after %s was written completely\n", path.c_str());
    return 130;
  }
  engine::installTempFileCleanup();
  return 0;
}

}  // namespace

int runPrepareCommand(const std::vector<std::string>& args) {
  std::signal(SIGINT, onInterrupt);  // from the start: Ctrl-C at any point writes nothing
  CommandLine cl = prepareCommandLine();
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().empty() || !cl.has("out"))
    return fail("expected INPUT... and --out DATASET.npz (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);
  auto options = readPrepareOptions(cl);
  if (!options.ok()) return fail(options.error().message(), 2);
  PrepareSources src;
  if (auto st = readSplit(cl, &src.in.split); !st.ok()) return fail(st.error().message(), 2);
  if (int rc = loadInputs(cl, src)) return rc;

  printPlan(cl, src.in, *options);
  const auto start = std::chrono::steady_clock::now();
  std::optional<engine::MotionDataset> dataset;
  if (int rc = makeDataset(args, src.in, *options, start, &dataset)) return rc;
  if (int rc = writeDataset(*dataset, cl.get("out"))) return rc;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (cl.has("verbose")) {
    for (const auto& [path, reason] : dataset->skipped)
      std::printf("  skipped %s: %s\n", path.c_str(), reason.c_str());
  }
  printPrepareSummary(*dataset, seconds, cl.get("out"));
  return 0;
}

}  // namespace mojo::app
