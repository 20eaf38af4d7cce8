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

CommandLine prepareCommandLine() {
  return CommandLine(
      "mojo prepare [options] INPUT... --out DATASET.npz",
      "Turns motion capture into a MOJO dataset: every clip (files, folders, glob patterns,\n"
      "MANIFEST.csv lists) is retargeted onto the body model (one shape per skeleton), its\n"
      "markers and 22 joints resampled to --fps by the true frame rate, cut into windows of\n"
      "--past + --future frames, each in the canonical frame of its first frame. Splits by\n"
      "performer (default: ../shared/data/mocap/README.md). Bad clips are skipped with a\n"
      "reason. The file is written atomically; Ctrl-C stops without writing.",
      {{"out", "FILE", "the dataset (.npz, format in engine/motion/motion_dataset.h)", ""},
       forceOption(),
       {"model", "MODEL.npz", "body model", engine::defaultBodyPath()},
       {"layouts", "L1,L2",
        "marker layouts: names (the model's assets/markers/<model>_NAME.json) or files",
        "CMU41,SSM2_67"},
       {"fps", "FPS", "dataset frame rate", "15"},
       {"past", "N", "observed frames per window", "15"},
       {"future", "N", "predicted frames per window", "45"},
       {"stride", "N", "frames between window starts (0 = window length: no overlap)", "0"},
       {"mirror", "", "also store a left/right mirrored copy of every window", ""},
       {"no-sequences", "",
        "do not store the clips whole (training then uses the fixed windows only)", ""},
       {"threads", "N", "worker threads (0 = all cores)", "0"},
       {"split-rules", "FILE.json", "split rules (see docs/dataset.md); default: by performer", ""},
       {"unmatched", "SPLIT", "split of clips no rule matches: train, validation, test, exclude",
        "train"},
       {"units", "UNIT", "length unit of the clips (see mojo info)", "auto"},
       {"amass-model", "MODEL.npz", "SMPL-X/SMPL-H file to evaluate AMASS .npz clips with", ""},
       {"max-error-mm", "MM", "skip clips whose mean retargeting error exceeds this", "50"},
       {"max-jump", "M", "drop windows with a frame-to-frame marker jump above this (metres)",
        "1.0"},
       {"max-accel", "M", "drop windows with a marker second difference above this (m/frame^2)",
        "0.75"},
       {"ground", "MODE", "clip (each clip's floor from its lowest markers) or recorded (z = 0)",
        "clip"},
       {"shape-frames", "N", "frames per skeleton for the shape fit", "30"},
       {"verbose", "", "list every skipped clip with its reason", ""}});
}

// A number option within [lo, hi]; false when it is not a number or out of range.
bool numberOption(const CommandLine& cl, const char* name, double lo, double hi, double* out) {
  auto v = cl.getDouble(name);
  if (!v.ok() || !(*v >= lo && *v <= hi)) return false;
  *out = *v;
  return true;
}

// The options of the preparation, each checked (frames whole, lengths in metres).
engine::Expected<engine::PrepareOptions> readPrepareOptions(const CommandLine& cl) {
  engine::PrepareOptions options;
  auto number = [&](const char* name, double lo, double hi, double* out) {
    return numberOption(cl, name, lo, hi, out);
  };
  using engine::Error;
  double past = 0, future = 0, stride = 0, threads = 0, max_error_mm = 0, shape_frames = 0;
  if (!number("fps", 1, 1000, &options.fps)) return Error("--fps: expected 1 to 1000");
  if (!number("past", 1, 10000, &past) || past != std::floor(past))
    return Error("--past: expected a whole number of frames >= 1");
  if (!number("future", 1, 10000, &future) || future != std::floor(future))
    return Error("--future: expected a whole number of frames >= 1");
  if (!number("stride", 0, 100000, &stride) || stride != std::floor(stride))
    return Error("--stride: expected a whole number of frames >= 0");
  if (!number("threads", 0, 1024, &threads)) return Error("--threads: expected 0 to 1024");
  if (!number("max-error-mm", 0.001, 1e6, &max_error_mm))
    return Error("--max-error-mm: expected a positive number of millimetres");
  if (!number("max-jump", 1e-6, 1e6, &options.max_marker_jump))
    return Error("--max-jump: expected a positive number of metres");
  if (!number("max-accel", 1e-6, 1e6, &options.max_marker_accel))
    return Error("--max-accel: expected a positive number of metres per frame^2");
  options.ground = cl.get("ground");
  if (!number("shape-frames", 1, 1000, &shape_frames))
    return Error("--shape-frames: expected 1 to 1000");
  options.past_frames = static_cast<int>(past);
  options.future_frames = static_cast<int>(future);
  options.stride = static_cast<int>(stride);
  options.threads = static_cast<int>(threads);
  options.max_mean_error = max_error_mm / 1e3;  // metres
  options.retarget.shape_frames = static_cast<int>(shape_frames);
  options.mirror = cl.has("mirror");
  options.sequences = !cl.has("no-sequences");
  options.units = cl.get("units");
  options.amass_model = cl.get("amass-model");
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
      " stride %d%s, split rules: %s\n",
      in.clips.size(), in.model_path.c_str(), in.model_hash.c_str(), cl.get("layouts").c_str(),
      options.fps, options.past_frames, options.future_frames, options.windowStride(),
      options.mirror ? ", mirrored copies" : "", in.split.name.c_str());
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
