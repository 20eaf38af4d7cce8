// `mojo prepare INPUT... --out DATASET.npz`: mocap clips -> the MOJO training dataset
// (engine/fit/dataset_builder.h; the file format in engine/motion/motion_dataset.h). Prints a
// progress bar on a terminal, a summary of the data used per split and per source folder
// (retargeting accuracy, statures, ground, smoothness, body deformation of the ground truth) and
// every skipped clip with its reason. Ctrl-C stops cleanly: nothing is written.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "app/cli/command_line.h"
#include "app/cli/commands.h"
#include "engine/body/body_model_file.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/dataset_builder.h"
#include "engine/io/file_io.h"
#include "engine/io/temp_file.h"
#include "engine/metrics/body_deformation.h"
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

// The folder below the inputs' common root that holds a clip ("cmu_mb" for
// .../data/mocap/cmu_mb/01/01_01.bvh.gz when all of data/mocap was given).
std::string sourceLabel(const std::string& path, const std::string& root) {
  std::string rel = path.substr(std::min(root.size(), path.size()));
  while (!rel.empty() && rel[0] == '/') rel.erase(0, 1);
  const auto slash = rel.find('/');
  return slash == std::string::npos ? "." : rel.substr(0, slash);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

void printSummary(const engine::MotionDataset& d, double seconds, const std::string& out) {
  std::string root;
  for (std::size_t i = 0; i < d.clips.size(); ++i) {
    const std::string dir = std::filesystem::path(d.clips[i].path).parent_path().string() + "/";
    if (i == 0) {
      root = dir;
    } else {
      std::size_t k = 0;
      while (k < root.size() && k < dir.size() && root[k] == dir[k]) ++k;
      root = root.substr(0, k);
    }
  }
  if (d.clips.size() > 1) root = root.substr(0, root.rfind('/') + 1);
  const int T = d.windowFrames();
  std::printf(
      "\n%d windows of %d frames at %g fps (%d past + %d future), stride %d, from %zu clips"
      " in %.1f s\n",
      d.numWindows(), T, d.fps, d.past_frames, d.future_frames, d.stride, d.clips.size(), seconds);
  for (std::size_t s = 0; s < d.splits.size(); ++s) {
    int windows = 0, mirrored = 0, clips = 0;
    for (int w = 0; w < d.numWindows(); ++w) {
      if (d.window_split[w] == static_cast<int>(s)) ++windows, mirrored += d.window_mirrored[w];
    }
    for (const auto& c : d.clips) clips += c.split == d.splits[s];
    if (clips == 0) continue;
    long frames = 0;
    for (const auto& q : d.sequences) frames += q.split == static_cast<int>(s) ? q.frames : 0;
    std::printf("  %-10s %4d clips, %5d windows (%d mirrored), %.1f minutes of windows",
                d.splits[s].c_str(), clips, windows, mirrored, windows * T / d.fps / 60.0);
    if (d.hasSequences())
      std::printf(", %.1f minutes of sequences (mirrored copies included)", frames / d.fps / 60);
    std::printf("\n");
  }
  // Per source folder: retargeting accuracy, statures, ground, smoothness, deformation.
  const int l0 = 0;
  const int M = static_cast<int>(d.layouts[l0].markers.size());
  auto groups = engine::deformationGroups(d.layouts[l0].markers);
  std::map<std::string, std::vector<int>> by_source;
  for (std::size_t c = 0; c < d.clips.size(); ++c)
    by_source[sourceLabel(d.clips[c].path, root)].push_back(static_cast<int>(c));
  std::printf(
      "\nper source (joint errors are retargeting residuals; ground = lowest %s marker per"
      " window; jump = largest frame-to-frame marker move; deformation of the ground truth"
      " in mm, head / upper / lower torso):\n",
      d.layouts[l0].name.c_str());
  std::printf("  %-14s %5s %7s %9s %9s %14s %9s %9s %18s\n", "source", "clips", "windows",
              "mean mm", "p95 mm", "statures m", "ground mm", "jump m", "deformation mm");
  for (const auto& [label, clips] : by_source) {
    std::vector<double> means, p95s, ground, jumps;
    std::set<int> groups_seen;
    double smin = 1e9, smax = 0;
    double def[3] = {0, 0, 0};
    int windows = 0;
    std::set<int> in_source(clips.begin(), clips.end());
    for (int c : clips) {
      means.push_back(d.clips[c].mean_error);
      p95s.push_back(d.clips[c].p95_error);
      smin = std::min(smin, d.clips[c].stature), smax = std::max(smax, d.clips[c].stature);
    }
    for (int w = 0; w < d.numWindows(); ++w) {
      if (!in_source.count(d.window_clip[w])) continue;
      ++windows;
      jumps.push_back(d.window_max_jump[w]);
      const float* m = d.markers[l0].data() + static_cast<std::size_t>(w) * T * M * 3;
      double lo = 1e9;
      std::vector<std::vector<Eigen::Vector3d>> frames(d.future_frames);
      for (int t = 0; t < T; ++t) {
        for (int k = 0; k < M; ++k) {
          const float* p = m + (static_cast<std::size_t>(t) * M + k) * 3;
          lo = std::min(lo, double(p[2]));
          if (t >= d.past_frames) frames[t - d.past_frames].emplace_back(p[0], p[1], p[2]);
        }
      }
      ground.push_back(lo);
      if (groups.ok()) {
        auto b = engine::bodyDeformation(frames, *groups);
        def[0] += b.head, def[1] += b.upper_torso, def[2] += b.lower_torso;
      }
    }
    double mean_all = 0;
    for (double v : means) mean_all += v;
    mean_all /= std::max<std::size_t>(1, means.size());
    char deformation[64] = "-";
    if (groups.ok() && windows > 0)
      std::snprintf(deformation, sizeof deformation, "%.1f / %.1f / %.1f", 1e3 * def[0] / windows,
                    1e3 * def[1] / windows, 1e3 * def[2] / windows);
    std::printf("  %-14s %5zu %7d %9.1f %9.1f %6.2f - %5.2f %9.1f %9.2f %18s\n", label.c_str(),
                clips.size(), windows, 1e3 * mean_all, 1e3 * percentile(p95s, 0.5), smin, smax,
                1e3 * percentile(ground, 0.5), jumps.empty() ? 0.0 : percentile(jumps, 1.0),
                deformation);
  }
  // Spine and neck bends per source: the frame-weighted share beyond 35 degrees while the
  // source's own spine bends less, and the largest 95th percentile and maximum over its clips.
  std::printf(
      "\nspine and neck bend from rest per source (degrees; spine1 / spine2 / spine3 / neck):\n");
  std::printf("  %-14s %26s %26s %30s\n", "source", "p95 (worst clip)", "max",
              "share > 35 (source less) %");
  for (const auto& [label, clips] : by_source) {
    double p95[4] = {0}, mx[4] = {0}, over[4] = {0};
    double frames = 0;
    for (int c : clips) {
      const auto& k = d.clips[c];
      if (k.spine_bend_p95.size() != 4 || k.spine_bend_over.size() != 4) continue;
      frames += k.frames;
      for (int j = 0; j < 4; ++j) {
        p95[j] = std::max(p95[j], k.spine_bend_p95[j]);
        mx[j] = std::max(mx[j], k.spine_bend_max[j]);
        over[j] += k.spine_bend_over[j] * k.frames;
      }
    }
    if (frames == 0) continue;
    std::printf(
        "  %-14s %5.0f / %4.0f / %4.0f / %4.0f  %5.0f / %4.0f / %4.0f / %4.0f  %6.2f / %5.2f / "
        "%5.2f / %5.2f\n",
        label.c_str(), p95[0], p95[1], p95[2], p95[3], mx[0], mx[1], mx[2], mx[3],
        100 * over[0] / frames, 100 * over[1] / frames, 100 * over[2] / frames,
        100 * over[3] / frames);
  }
  // Per skeleton (performer): one fitted shape each.
  std::map<int, std::vector<int>> by_group;
  for (std::size_t c = 0; c < d.clips.size(); ++c)
    by_group[d.clips[c].skeleton_group].push_back(static_cast<int>(c));
  std::printf("\nper skeleton (one fitted shape per performer's skeleton):\n");
  std::printf("  %-5s %-34s %5s %10s %9s %9s\n", "group", "first clip", "clips", "stature m",
              "mean mm", "p95 mm");
  for (const auto& [g, clips] : by_group) {
    double mean = 0;
    std::vector<double> p95;
    for (int c : clips) mean += d.clips[c].mean_error, p95.push_back(d.clips[c].p95_error);
    std::string first =
        d.clips[clips[0]].path.substr(std::min(root.size(), d.clips[clips[0]].path.size()));
    if (first.size() > 34) first = "..." + first.substr(first.size() - 31);
    std::printf("  %-5d %-34s %5zu %10.3f %9.1f %9.1f\n", g, first.c_str(), clips.size(),
                d.clips[clips[0]].stature, 1e3 * mean / clips.size(), 1e3 * percentile(p95, 0.5));
  }
  if (!d.skipped.empty()) {
    std::map<std::string, int> reasons;
    for (const auto& [path, reason] : d.skipped) {
      std::string key = reason.substr(0, reason.find(':'));
      ++reasons[key];
    }
    std::printf("\nskipped %zu clip(s) or windows:\n", d.skipped.size());
    for (const auto& [reason, n] : reasons) std::printf("  %4d  %s\n", n, reason.c_str());
    std::printf(
        "(every skipped clip and its reason is in the dataset metadata, \"skipped\"; "
        "--verbose lists them here)\n");
  }
  std::printf("\nwrote %s\n", out.c_str());
}

}  // namespace

int runPrepareCommand(const std::vector<std::string>& args) {
  std::signal(SIGINT, onInterrupt);  // from the start: Ctrl-C at any point writes nothing
  CommandLine cl(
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
  if (auto st = cl.parse(args); !st.ok()) return fail(st.error().message(), 2);
  if (cl.helpRequested()) return std::printf("%s", cl.helpText().c_str()), 0;
  if (cl.positional().empty() || !cl.has("out"))
    return fail("expected INPUT... and --out DATASET.npz (see --help)", 2);
  if (auto why = refuseExistingOutput(cl.get("out"), cl.has("force")); !why.empty())
    return fail(why, 2);

  engine::PrepareOptions options;
  auto number = [&](const char* name, double lo, double hi, double* out) -> bool {
    auto v = cl.getDouble(name);
    if (!v.ok() || !(*v >= lo && *v <= hi)) return false;
    *out = *v;
    return true;
  };
  double past = 0, future = 0, stride = 0, threads = 0, max_error_mm = 0, shape_frames = 0;
  if (!number("fps", 1, 1000, &options.fps)) return fail("--fps: expected 1 to 1000", 2);
  if (!number("past", 1, 10000, &past) || past != std::floor(past))
    return fail("--past: expected a whole number of frames >= 1", 2);
  if (!number("future", 1, 10000, &future) || future != std::floor(future))
    return fail("--future: expected a whole number of frames >= 1", 2);
  if (!number("stride", 0, 100000, &stride) || stride != std::floor(stride))
    return fail("--stride: expected a whole number of frames >= 0", 2);
  if (!number("threads", 0, 1024, &threads)) return fail("--threads: expected 0 to 1024", 2);
  if (!number("max-error-mm", 0.001, 1e6, &max_error_mm))
    return fail("--max-error-mm: expected a positive number of millimetres", 2);
  if (!number("max-jump", 1e-6, 1e6, &options.max_marker_jump))
    return fail("--max-jump: expected a positive number of metres", 2);
  if (!number("max-accel", 1e-6, 1e6, &options.max_marker_accel))
    return fail("--max-accel: expected a positive number of metres per frame^2", 2);
  options.ground = cl.get("ground");
  if (!number("shape-frames", 1, 1000, &shape_frames))
    return fail("--shape-frames: expected 1 to 1000", 2);
  options.past_frames = static_cast<int>(past);
  options.future_frames = static_cast<int>(future);
  options.stride = static_cast<int>(stride);
  options.threads = static_cast<int>(threads);
  options.max_mean_error = max_error_mm / 1e3;
  options.retarget.shape_frames = static_cast<int>(shape_frames);
  options.mirror = cl.has("mirror");
  options.sequences = !cl.has("no-sequences");
  options.units = cl.get("units");
  options.amass_model = cl.get("amass-model");
  if (auto st = options.validate(); !st.ok()) return fail(st.error().message(), 2);

  engine::PrepareInputs in;
  if (cl.has("split-rules")) {
    auto rules = engine::SplitRules::load(cl.get("split-rules"));
    if (!rules.ok()) return fail(rules.error().message(), 2);
    in.split = *rules;
  }
  if (cl.has("unmatched") || !cl.has("split-rules")) {
    const std::string u = cl.get("unmatched");
    if (u != "train" && u != "validation" && u != "test" && u != "exclude")
      return fail("--unmatched: expected train, validation, test or exclude", 2);
    in.split.unmatched = u == "exclude" ? "" : u;
  }
  in.model_path = cl.get("model");
  auto model_bytes = engine::readFile(in.model_path);
  if (!model_bytes.ok()) return fail(model_bytes.error().message());
  in.model_hash = engine::fnv1a64Hex(*model_bytes);
  auto model = engine::loadBodyModel(in.model_path);
  if (!model.ok()) return fail(model.error().message());
  in.model = &*model;
  std::vector<engine::MarkerLayout> layouts;
  for (const auto& name : splitComma(cl.get("layouts"))) {
    auto layout = engine::loadMarkerLayout(engine::markerLayoutPath(cl.get("model"), name));
    if (!layout.ok()) return fail("--layouts: " + layout.error().message(), 2);
    if (auto st = layout->validateFor(*model); !st.ok()) return fail(st.error().message(), 2);
    layouts.push_back(*layout);
  }
  if (layouts.empty()) return fail("--layouts: at least one layout is needed", 2);
  for (const auto& l : layouts) in.layouts.push_back(&l);
  auto clips = engine::discoverClips(cl.positional());
  if (!clips.ok()) return fail(clips.error().message(), 2);
  if (clips->empty()) return fail("no motion files (.bvh, .amc, .npz, optionally .gz) found", 2);
  in.clips = *clips;

  const bool tty = isatty(fileno(stderr));
  std::printf(
      "mojo prepare: %zu clip(s), body %s (fnv1a64 %s), layouts %s, %g fps, windows %d + %d,"
      " stride %d%s, split rules: %s\n",
      in.clips.size(), in.model_path.c_str(), in.model_hash.c_str(), cl.get("layouts").c_str(),
      options.fps, options.past_frames, options.future_frames, options.windowStride(),
      options.mirror ? ", mirrored copies" : "", in.split.name.c_str());
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  std::string last_stage;
  int last_percent = -1;
  auto progress = [&](const engine::PrepareProgress& p) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int percent = p.total > 0 ? 100 * p.done / p.total : 100;
    if (tty) {
      const int width = 30, filled = width * percent / 100;
      std::fprintf(stderr, "\r  %-8s [%s%s] %4d/%-4d %3d%%  windows %d  skipped %d  %.0f s ",
                   p.stage.c_str(), std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), p.done, p.total, percent, p.windows,
                   p.skipped, elapsed);
      if (p.done == p.total) std::fprintf(stderr, "\n");
    } else if (p.stage != last_stage || percent / 25 != last_percent / 25 || p.done == p.total) {
      std::fprintf(stderr, "  %s %d/%d (%d%%), windows %d, skipped %d, %.0f s\n", p.stage.c_str(),
                   p.done, p.total, percent, p.windows, p.skipped, elapsed);
    }
    last_stage = p.stage;
    last_percent = percent;
  };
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
  if (auto st = engine::writeMotionDataset(*dataset, cl.get("out")); !st.ok())
    return fail(st.error().message());
  if (g_interrupted.load()) {
    // The file was complete and renamed into place before the interrupt was seen: keep it.
    std::printf("interrupted after %s was written completely\n", cl.get("out").c_str());
    return 130;
  }
  engine::installTempFileCleanup();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (cl.has("verbose")) {
    for (const auto& [path, reason] : dataset->skipped)
      std::printf("  skipped %s: %s\n", path.c_str(), reason.c_str());
  }
  printSummary(*dataset, seconds, cl.get("out"));
  return 0;
}

}  // namespace mojo::app
