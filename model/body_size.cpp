#include "model/body_size.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace mojo::model {

using engine::Error;

namespace {

// Marker names of the five segments, then the same on the SMPL joints.
struct SegmentNames {
  const char *a, *b, *c;
};
constexpr SegmentNames kMarkerSegments[] = {{"LKNE", "LANK", "LANK"},
                                            {"RKNE", "RANK", "RANK"},
                                            {"LFWT", "LKNE", "LKNE"},
                                            {"RFWT", "RKNE", "RKNE"},
                                            {"C7", "LBWT", "RBWT"}};
constexpr SegmentNames kJointSegments[] = {{"left_knee", "left_ankle", "left_ankle"},
                                           {"right_knee", "right_ankle", "right_ankle"},
                                           {"left_hip", "left_knee", "left_knee"},
                                           {"right_hip", "right_knee", "right_knee"},
                                           {"neck", "pelvis", "pelvis"}};

}  // namespace

engine::Expected<BodySizeMeasure> bodySizeMeasure(const std::vector<std::string>& names) {
  auto index = [&](const char* n) -> int {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  };
  // The markers' segments when the points have them, else the joints'.
  std::string missing;
  for (const auto* table : {&kMarkerSegments, &kJointSegments}) {
    BodySizeMeasure m;
    m.points = static_cast<int>(names.size());
    for (const SegmentNames& s : *table) {
      const BodySizeMeasure::Segment seg{index(s.a), index(s.b), index(s.c)};
      for (const auto& [i, n] : {std::pair{seg.a, s.a}, {seg.b, s.b}, {seg.c, s.c}})
        if (i < 0 && missing.empty()) missing = n;
      if (seg.a < 0 || seg.b < 0 || seg.c < 0) break;
      m.segments.push_back(seg);
    }
    if (m.segments.size() == std::size(*table)) return m;
  }
  return Error("body size: the points have no '" + missing +
               "' (needs the CMU-41 / SSM2-67 markers LKNE, LANK, LFWT, C7, LBWT or the SMPL "
               "joints left_knee, left_ankle, left_hip, neck, pelvis and their right sides)");
}

engine::Expected<double> BodySizeMeasure::measure(const std::vector<float>& frames) const {
  const std::size_t per_frame = static_cast<std::size_t>(points) * 3;
  if (points <= 0 || frames.empty() || frames.size() % per_frame != 0)
    return Error("body size: " + std::to_string(frames.size()) +
                 " values are not whole frames of " + std::to_string(points) + " points");
  const std::size_t n = frames.size() / per_frame;
  double sum = 0;
  for (std::size_t f = 0; f < n; ++f) {
    const float* p = frames.data() + f * per_frame;
    for (const Segment& s : segments) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double mid = 0.5 * (double(p[3 * s.b + k]) + double(p[3 * s.c + k]));
        d2 += (double(p[3 * s.a + k]) - mid) * (double(p[3 * s.a + k]) - mid);
      }
      sum += std::sqrt(d2);
    }
  }
  const double size = sum / double(n);
  if (!std::isfinite(size)) return Error("body size: the frames hold non-finite values");
  if (!(size > 0)) return Error("body size: the points coincide (size 0)");
  return size;
}

engine::Expected<double> medianHistorySize(const BodySizeMeasure& measure,
                                           const std::vector<float>& windows, int n, int T, int P) {
  const std::size_t per_frame = static_cast<std::size_t>(measure.points) * 3;
  if (n < 1 || P < 1 || P > T ||
      windows.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(T) * per_frame)
    return Error("body size: expected " + std::to_string(n) + " windows of " + std::to_string(T) +
                 " frames x " + std::to_string(measure.points) + " points");
  std::vector<double> sizes;
  for (int w = 0; w < n; ++w) {
    const auto first = windows.begin() + static_cast<std::ptrdiff_t>(w * T * per_frame);
    auto s = measure.measure(
        std::vector<float>(first, first + static_cast<std::ptrdiff_t>(P * per_frame)));
    if (!s.ok())
      return Error("window " + std::to_string(w) + " of " + std::to_string(n) + ": " +
                   s.error().message());
    sizes.push_back(*s);
  }
  std::sort(sizes.begin(), sizes.end());
  const std::size_t h = sizes.size() / 2;
  return sizes.size() % 2 ? sizes[h] : 0.5 * (sizes[h - 1] + sizes[h]);
}

double sizeScale(double reference, double size) {
  if (!(reference > 0) || !(size > 0)) return 1.0;
  return std::clamp(reference / size, kMinSizeScale, kMaxSizeScale);
}

engine::Expected<std::vector<double>> normalizeWindowSizes(const BodySizeMeasure& measure,
                                                           double reference, float* windows,
                                                           std::size_t values, int n, int T,
                                                           int P) {
  if (!(reference > 0) || !std::isfinite(reference))
    return Error("body size: the reference must be a positive size in metres, not " +
                 std::to_string(reference));
  const std::size_t per_frame = static_cast<std::size_t>(measure.points) * 3;
  const std::size_t per_window = static_cast<std::size_t>(std::max(T, 0)) * per_frame;
  if (n < 0 || P < 1 || P > T || values != static_cast<std::size_t>(n) * per_window ||
      (n > 0 && windows == nullptr))
    return Error("body size: expected " + std::to_string(n) + " windows of " + std::to_string(T) +
                 " frames x " + std::to_string(measure.points) + " points (" +
                 std::to_string(static_cast<std::size_t>(n) * per_window) + " values), got " +
                 std::to_string(values) + " values and " + std::to_string(P) + " history frames");
  std::vector<double> scales(static_cast<std::size_t>(n), 1.0);
  for (int w = 0; w < n; ++w) {
    float* first = windows + static_cast<std::size_t>(w) * per_window;
    auto size = measure.measure(std::vector<float>(first, first + P * per_frame));
    if (!size.ok()) continue;  // left as it is (the trainer skips non-finite batches)
    const double r = sizeScale(reference, *size);
    scales[static_cast<std::size_t>(w)] = r;
    for (std::size_t i = 0; i < per_window; ++i) first[i] = static_cast<float>(first[i] * r);
  }
  return scales;
}

}  // namespace mojo::model
