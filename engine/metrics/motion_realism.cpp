#include "engine/metrics/motion_realism.h"

#include <cmath>
#include <cstddef>

namespace mojo::engine {

std::vector<double> meanMotionPerFrame(const float* seq, int K, int T, int D) {
  if (T < 2 || K < 1 || D < 3) return {};
  const int N = D / 3;
  std::vector<double> motion(T - 1, 0.0);
  for (int k = 0; k < K; ++k) {
    for (int t = 1; t < T; ++t) {
      const float* a = seq + (static_cast<std::size_t>(k) * T + t - 1) * D;
      const float* b = a + D;
      double sum = 0;
      for (int n = 0; n < N; ++n) {
        const double dx = double(b[3 * n]) - a[3 * n], dy = double(b[3 * n + 1]) - a[3 * n + 1],
                     dz = double(b[3 * n + 2]) - a[3 * n + 2];
        sum += std::sqrt(dx * dx + dy * dy + dz * dz);
      }
      motion[t - 1] += sum / N;
    }
  }
  for (double& m : motion) m /= K;
  return motion;
}

double cumulativeMotionDistance(const std::vector<double>& motion, double reference) {
  const int T = static_cast<int>(motion.size()) + 1;
  double cmd = 0;
  for (int t = 1; t < T; ++t) cmd += (T - t) * std::abs(motion[t - 1] - reference);
  return cmd;
}

double meanOf(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double s = 0;
  for (double v : values) s += v;
  return s / static_cast<double>(values.size());
}

double averagePairwiseDistance(const std::vector<const float*>& futures, int T, int D) {
  const std::size_t n = futures.size();
  if (n < 2) return 0.0;
  const std::size_t values = static_cast<std::size_t>(T) * D;
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      double s = 0;
      for (std::size_t v = 0; v < values; ++v) {
        const double e = double(futures[i][v]) - double(futures[j][v]);
        s += e * e;
      }
      total += std::sqrt(s);
    }
  }
  return total / (static_cast<double>(n) * (n - 1) / 2);
}

}  // namespace mojo::engine
