#include "engine/metrics/take_metrics.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/metrics/motion_metrics.h"

namespace mojo::engine {
namespace {

Eigen::Vector3d at(const float* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * (v.size() - 1)))];
}

// Head (joint 15) over the lower ankle (joints 7, 8) at frame f, metres (Y up).
double headHeight(const Take& t, int f) {
  const float* j = t.jointsAt(f);
  return j[15 * 3 + 1] - std::min(j[7 * 3 + 1], j[8 * 3 + 1]);
}

// The largest marker displacement from frame f - 1 to f, and of its change from the step before.
double markerStep(const Take& t, int f) {
  double s = 0;
  for (int m = 0; m < t.numMarkers(); ++m)
    s = std::max(s, (at(t.markersAt(f) + 3 * m) - at(t.markersAt(f - 1) + 3 * m)).norm());
  return s;
}
double markerAccel(const Take& t, int f) {
  double s = 0;
  for (int m = 0; m < t.numMarkers(); ++m)
    s = std::max(s, (at(t.markersAt(f) + 3 * m) - 2 * at(t.markersAt(f - 1) + 3 * m) +
                     at(t.markersAt(f - 2) + 3 * m))
                        .norm());
  return s;
}

TakeSegmentStats segmentStats(const Take& t, int first, int frames, double source_head,
                              const TakeMetricsOptions& o, int lhee, int rhee) {
  TakeSegmentStats s;
  s.first = first, s.frames = frames;
  const int M = t.numMarkers();
  std::vector<double> heads;
  int upright = 0, still = 0;
  double depth = 0;
  // Z-up frames for the skating ratio: (x, y, z) Y up -> (x, -z, y).
  std::vector<std::vector<Eigen::Vector3d>> zup;
  for (int f = first; f < first + frames; ++f) {
    const double h = headHeight(t, f);
    heads.push_back(h);
    upright += h >= o.upright_share * source_head;
    double lowest = 1e9;
    for (int m = 0; m < M; ++m) lowest = std::min<double>(lowest, t.markersAt(f)[3 * m + 1]);
    depth += std::max(0.0, -lowest);
    if (f > 0) {
      double moved = 0;
      for (int m = 0; m < M; ++m)
        moved += (at(t.markersAt(f) + 3 * m) - at(t.markersAt(f - 1) + 3 * m)).norm();
      still += moved / M * t.fps < o.still_speed;
      const float* a = t.jointsAt(f - 1);
      const float* b = t.jointsAt(f);
      s.travel += std::hypot(b[0] - a[0], b[2] - a[2]);
    }
  }
  if (lhee >= 0 && rhee >= 0) {
    for (int f = std::max(0, first - 1); f < first + frames; ++f) {
      std::vector<Eigen::Vector3d> frame;
      for (int m = 0; m < M; ++m) {
        const Eigen::Vector3d p = at(t.markersAt(f) + 3 * m);
        frame.emplace_back(p.x(), -p.z(), p.y());
      }
      zup.push_back(std::move(frame));
    }
    s.skating = footSkatingRatio(zup, lhee, rhee);
  }
  s.head_height = median(heads);
  s.upright = frames > 0 ? double(upright) / frames : 0;
  s.still = frames > 0 ? double(still) / frames : 0;
  s.ground_penetration = frames > 0 ? depth / frames : 0;
  return s;
}

}  // namespace

Expected<TakeStats> takeStats(const Take& t, const TakeMetricsOptions& o) {
  MOJO_RETURN_IF_ERROR(t.validate());
  if (!(o.segment_seconds > 0) || !(o.upright_share > 0) || !(o.still_speed > 0))
    return Error("take metrics: segment_seconds, upright_share and still_speed must be positive");
  const int T = t.frames(), src = t.source_frames;
  int lhee = -1, rhee = -1;
  for (int m = 0; m < t.numMarkers(); ++m) {
    if (t.marker_names[m] == "LHEE") lhee = m;
    if (t.marker_names[m] == "RHEE") rhee = m;
  }
  TakeStats s;
  std::vector<double> heads;
  for (int f = 0; f < src; ++f) heads.push_back(headHeight(t, f));
  s.source_head_height = median(heads);
  const int seg = std::max(1, static_cast<int>(std::lround(o.segment_seconds * t.fps)));
  for (int first = src; first < T; first += seg)
    s.segments.push_back(
        segmentStats(t, first, std::min(seg, T - first), s.source_head_height, o, lhee, rhee));
  if (T > src) s.continuation = segmentStats(t, src, T - src, s.source_head_height, o, lhee, rhee);
  // Steps across seams (frame seam - 1 -> seam) and inside kept futures (both frames in one).
  const std::set<int> seams(t.seams.begin(), t.seams.end());
  std::vector<double> steps, accels;
  for (int f = src + 1; f < T; ++f) {
    if (seams.count(f)) continue;
    steps.push_back(markerStep(t, f));
    if (!seams.count(f - 1)) accels.push_back(markerAccel(t, f));
  }
  for (int seam : t.seams) {
    if (seam < 1 || seam >= T) continue;
    s.seam_steps.push_back(markerStep(t, seam));
    // Both second differences that straddle the seam.
    double a = seam >= 2 ? markerAccel(t, seam) : 0.0;
    if (seam + 1 < T) a = std::max(a, markerAccel(t, seam + 1));
    s.seam_accels.push_back(a);
  }
  s.inside_step_p99 = percentile(steps, 0.99);
  s.inside_accel_p99 = percentile(accels, 0.99);
  return s;
}

}  // namespace mojo::engine
