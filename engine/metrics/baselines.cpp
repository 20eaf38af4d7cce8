#include "engine/metrics/baselines.h"

#include <algorithm>
#include <cmath>

namespace mojo::engine {

const std::vector<std::string>& baselineNames() {
  static const std::vector<std::string> names = {"zero_velocity", "constant_velocity",
                                                 "rigid_velocity", "rigid_translations"};
  return names;
}

Expected<BaselineFutures> predictBaseline(const std::string& name,
                                          const std::vector<float>& history, int P, int D, int F,
                                          double fps) {
  bool known = false;
  for (const auto& n : baselineNames()) known = known || n == name;
  if (!known) {
    std::string all;
    for (const auto& n : baselineNames()) all += (all.empty() ? "" : ", ") + n;
    return Error("baseline '" + name + "' is unknown (expected one of " + all + ")");
  }
  if (D < 3 || D % 3 != 0) return Error("baseline: dims must be a positive multiple of 3");
  if (P < 2 || F < 1 || !(fps > 0)) return Error("baseline: needs >= 2 past frames, >= 1 future");
  if (static_cast<long>(history.size()) != static_cast<long>(P) * D)
    return Error("baseline: the history holds " + std::to_string(history.size()) +
                 " values, expected " + std::to_string(P) + " x " + std::to_string(D));
  for (float v : history)
    if (!std::isfinite(v)) return Error("baseline: the history holds a non-finite value");
  const float* last = history.data() + static_cast<std::size_t>(P - 1) * D;
  const float* before = last - D;
  BaselineFutures out;
  out.frames = F, out.dims = D;
  // The last frame translated by (vx, vy) metres per frame, as one sample.
  auto translated = [&](double vx, double vy) {
    for (int t = 0; t < F; ++t)
      for (int k = 0; k < D; k += 3) {
        out.futures.push_back(static_cast<float>(last[k] + vx * (t + 1)));
        out.futures.push_back(static_cast<float>(last[k + 1] + vy * (t + 1)));
        out.futures.push_back(last[k + 2]);
      }
    ++out.samples;
  };
  if (name == "zero_velocity") {
    translated(0, 0);
  } else if (name == "constant_velocity") {
    for (int t = 0; t < F; ++t)
      for (int k = 0; k < D; ++k)
        out.futures.push_back(static_cast<float>(last[k] + (last[k] - before[k]) * (t + 1.0)));
    out.samples = 1;
  } else if (name == "rigid_velocity") {
    if (P < 6) return Error("baseline rigid_velocity: needs at least 6 past frames");
    const float* first = history.data() + static_cast<std::size_t>(P - 6) * D;
    double cx = 0, cy = 0;
    for (int k = 0; k < D; k += 3) cx += last[k] - first[k], cy += last[k + 1] - first[k + 1];
    const double n = D / 3.0;
    translated(cx / n / 5.0, cy / n / 5.0);
  } else {
    const double speeds[] = {0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0};  // m/s
    const double headings[] = {0, 45, -45, 90, -90, 135, -135};     // degrees from +y
    for (double h : headings)
      for (double s : speeds) {
        const double a = h * M_PI / 180.0, step = s / fps;
        translated(-std::sin(a) * step, std::cos(a) * step);  // +45 turns towards -x (left)
      }
    translated(0, 0);
  }
  return out;
}

}  // namespace mojo::engine

namespace mojo::engine {

double horizontalTravel(const float* from, const float* to, int D) {
  double dx = 0, dy = 0;
  for (int k = 0; k + 2 < D; k += 3) dx += to[k] - from[k], dy += to[k + 1] - from[k + 1];
  const double n = D / 3;
  return std::hypot(dx / n, dy / n);
}

TravelStats futureTravel(const float* last, const float* gt, const float* pred, int K, int F,
                         int D) {
  TravelStats s;
  s.recorded = horizontalTravel(last, gt + static_cast<std::size_t>(F - 1) * D, D);
  std::vector<double> t(K);
  for (int k = 0; k < K; ++k)
    t[k] = horizontalTravel(last, pred + (static_cast<std::size_t>(k) * F + F - 1) * D, D);
  std::sort(t.begin(), t.end());
  auto quantile = [&](double q) {
    const double pos = q * (K - 1);
    const int a = static_cast<int>(std::floor(pos));
    const int b = std::min(K - 1, a + 1);
    return t[a] + (pos - a) * (t[b] - t[a]);
  };
  s.median = quantile(0.5), s.p25 = quantile(0.25), s.p75 = quantile(0.75);
  return s;
}

}  // namespace mojo::engine
