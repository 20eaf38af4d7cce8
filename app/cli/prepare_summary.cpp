// The summary of `mojo prepare` (app/cli/prepare_summary.h): one function per table.
#include "app/cli/prepare_summary.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <vector>

#include "engine/metrics/body_deformation.h"

namespace mojo::app {
namespace {

// Clip indices grouped by a key (the source folder, the skeleton group).
template <typename Key>
using ClipGroups = std::map<Key, std::vector<int>>;

// The marker indices of the head, upper and lower torso (engine::deformationGroups).
using DeformationGroups = std::array<std::array<int, 4>, 3>;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// The folder every clip lies under, with its trailing '/' (for a single clip: its folder).
std::string commonRoot(const engine::MotionDataset& d) {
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
  return root;
}

// The folder below the inputs' common root that holds a clip ("cmu_mb" for
// .../data/mocap/cmu_mb/01/01_01.bvh.gz when all of data/mocap was given).
std::string sourceLabel(const std::string& path, const std::string& root) {
  std::string rel = path.substr(std::min(root.size(), path.size()));
  while (!rel.empty() && rel[0] == '/') rel.erase(0, 1);
  const auto slash = rel.find('/');
  return slash == std::string::npos ? "." : rel.substr(0, slash);
}

// The first line and, per split that has clips, its clips, windows and minutes.
void printSplits(const engine::MotionDataset& d, double seconds) {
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
    long frames = 0, copy_frames = 0;
    for (const auto& q : d.sequences) {
      if (q.split != static_cast<int>(s)) continue;
      (q.shape > 0 ? copy_frames : frames) += q.frames;
    }
    std::printf("  %-10s %4d clips, %5d windows (%d mirrored), %.1f minutes of windows",
                d.splits[s].c_str(), clips, windows, mirrored, windows * T / d.fps / 60.0);
    if (d.hasSequences())
      std::printf(", %.1f minutes of sequences (mirrored copies included)", frames / d.fps / 60);
    if (copy_frames > 0)
      std::printf(", %.1f more on other bodies (shape copies)", copy_frames / d.fps / 60);
    std::printf("\n");
  }
}

// The windows of one source, measured on the first layout's markers.
struct SourceWindows {
  int windows = 0;
  std::vector<double> ground;         // [windows] metres: the lowest marker z of each window
  std::vector<double> jumps;          // [windows] metres: the largest frame-to-frame marker move
  double deformation[3] = {0, 0, 0};  // metres, summed over the windows: head, upper, lower torso
};

SourceWindows measureSourceWindows(const engine::MotionDataset& d, const std::set<int>& in_source,
                                   const engine::Expected<DeformationGroups>& groups) {
  const int l0 = 0, T = d.windowFrames();
  const int M = static_cast<int>(d.layouts[l0].markers.size());
  SourceWindows out;
  for (int w = 0; w < d.numWindows(); ++w) {
    if (!in_source.count(d.window_clip[w])) continue;
    ++out.windows;
    out.jumps.push_back(d.window_max_jump[w]);
    const float* m = d.markers[l0].data() + static_cast<std::size_t>(w) * T * M * 3;  // [T, M, 3]
    double lo = 1e9;
    std::vector<std::vector<Eigen::Vector3d>> frames(d.future_frames);  // the future: [F][M]
    for (int t = 0; t < T; ++t) {
      for (int k = 0; k < M; ++k) {
        const float* p = m + (static_cast<std::size_t>(t) * M + k) * 3;
        lo = std::min(lo, double(p[2]));
        if (t >= d.past_frames) frames[t - d.past_frames].emplace_back(p[0], p[1], p[2]);
      }
    }
    out.ground.push_back(lo);
    if (groups.ok()) {
      auto b = engine::bodyDeformation(frames, *groups);
      out.deformation[0] += b.head, out.deformation[1] += b.upper_torso,
          out.deformation[2] += b.lower_torso;
    }
  }
  return out;
}

// Per source folder: retargeting accuracy, statures, ground, smoothness, deformation.
void printPerSource(const engine::MotionDataset& d, const ClipGroups<std::string>& by_source) {
  const int l0 = 0;
  auto groups = engine::deformationGroups(d.layouts[l0].markers);
  std::printf(
      "\nper source (joint errors are retargeting residuals; ground = lowest %s marker per"
      " window; jump = largest frame-to-frame marker move; deformation of the ground truth"
      " in mm, head / upper / lower torso):\n",
      d.layouts[l0].name.c_str());
  std::printf("  %-14s %5s %7s %9s %9s %14s %9s %9s %18s\n", "source", "clips", "windows",
              "mean mm", "p95 mm", "statures m", "ground mm", "jump m", "deformation mm");
  for (const auto& [label, clips] : by_source) {
    std::vector<double> means, p95s;  // metres, per clip
    double smin = 1e9, smax = 0;      // metres
    for (int c : clips) {
      means.push_back(d.clips[c].mean_error);
      p95s.push_back(d.clips[c].p95_error);
      smin = std::min(smin, d.clips[c].stature), smax = std::max(smax, d.clips[c].stature);
    }
    const SourceWindows sw =
        measureSourceWindows(d, std::set<int>(clips.begin(), clips.end()), groups);
    double mean_all = 0;
    for (double v : means) mean_all += v;
    mean_all /= std::max<std::size_t>(1, means.size());
    char deformation[64] = "-";
    if (groups.ok() && sw.windows > 0)
      std::snprintf(deformation, sizeof deformation, "%.1f / %.1f / %.1f",
                    1e3 * sw.deformation[0] / sw.windows, 1e3 * sw.deformation[1] / sw.windows,
                    1e3 * sw.deformation[2] / sw.windows);
    std::printf("  %-14s %5zu %7d %9.1f %9.1f %6.2f - %5.2f %9.1f %9.2f %18s\n", label.c_str(),
                clips.size(), sw.windows, 1e3 * mean_all, 1e3 * percentile(p95s, 0.5), smin, smax,
                1e3 * percentile(sw.ground, 0.5),
                sw.jumps.empty() ? 0.0 : percentile(sw.jumps, 1.0), deformation);
  }
}

// Spine and neck bends per source: the frame-weighted share beyond 35 degrees while the
// source's own spine bends less, and the largest 95th percentile and maximum over its clips.
void printSpineBends(const engine::MotionDataset& d, const ClipGroups<std::string>& by_source) {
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
}

// Per skeleton (performer): one fitted shape each.
void printPerSkeleton(const engine::MotionDataset& d, const std::string& root) {
  ClipGroups<int> by_group;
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
}

// The skipped clips and windows counted by reason (the text before its first ':').
void printSkipped(const engine::MotionDataset& d) {
  if (d.skipped.empty()) return;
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

}  // namespace

void printPrepareSummary(const engine::MotionDataset& d, double seconds, const std::string& out) {
  const std::string root = commonRoot(d);
  printSplits(d, seconds);
  ClipGroups<std::string> by_source;
  for (std::size_t c = 0; c < d.clips.size(); ++c)
    by_source[sourceLabel(d.clips[c].path, root)].push_back(static_cast<int>(c));
  printPerSource(d, by_source);
  printSpineBends(d, by_source);
  printPerSkeleton(d, root);
  printSkipped(d);
  std::printf("\nwrote %s\n", out.c_str());
}

}  // namespace mojo::app
