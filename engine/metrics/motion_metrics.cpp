#include "engine/metrics/motion_metrics.h"

#include <cmath>
#include <complex>

#include "engine/metrics/prediction_metrics.h"

namespace mojo::engine {

std::vector<std::vector<int>> multimodalGroups(const std::vector<float>& last, int n, int dims,
                                               double threshold) {
  std::vector<std::vector<int>> groups(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double s = 0;
      for (int d = 0; d < dims; ++d) {
        const double e = double(last[static_cast<std::size_t>(i) * dims + d]) -
                         double(last[static_cast<std::size_t>(j) * dims + d]);
        s += e * e;
      }
      if (std::sqrt(s) <= threshold) groups[i].push_back(j);
    }
  }
  return groups;
}

void multimodalErrors(const float* pred, int K, int T, int D,
                      const std::vector<const float*>& futures, double* mmade, double* mmfde) {
  double a = 0, f = 0;
  for (const float* gt : futures) {
    auto m = sampleSetMetrics(pred, gt, K, T, D);
    a += m.ade, f += m.fde;
  }
  const double n = futures.empty() ? 1.0 : static_cast<double>(futures.size());
  *mmade = a / n;
  *mmfde = f / n;
}

double spectrumEntropy(const float* seq, int count, int T, int D) {
  const double pi = 3.14159265358979323846;
  std::vector<std::complex<double>> twiddle(T);
  for (int k = 0; k < T; ++k) twiddle[k] = std::polar(1.0, -2 * pi * k / T);
  double total = 0;
  std::vector<double> power(T);
  for (int c = 0; c < count; ++c) {
    for (int d = 0; d < D; ++d) {
      double sum = 0;
      for (int k = 0; k < T; ++k) {
        std::complex<double> acc = 0;
        for (int t = 0; t < T; ++t)
          acc += double(seq[(static_cast<std::size_t>(c) * T + t) * D + d]) * twiddle[(k * t) % T];
        power[k] = std::norm(acc) + 1e-6;
        sum += power[k];
      }
      double h = 0;
      for (int k = 0; k < T; ++k) {
        const double p = power[k] / sum;
        h -= p * std::log(p);
      }
      total += h;
    }
  }
  return total / (static_cast<double>(count) * D);
}

double frequencySpectraEntropy(const float* pred, int K, const float* gt, int T, int D) {
  return (spectrumEntropy(pred, K, T, D) - spectrumEntropy(gt, 1, T, D)) / T;
}

double footSkatingRatio(const std::vector<std::vector<Eigen::Vector3d>>& frames, int lh, int rh,
                        double height, double step) {
  if (frames.size() < 2) return 0;
  int skating = 0;
  for (std::size_t t = 1; t < frames.size(); ++t) {
    auto horizontal = [&](int m) {
      const Eigen::Vector3d d = frames[t][m] - frames[t - 1][m];
      return std::hypot(d.x(), d.y());
    };
    const bool low = frames[t][lh].z() < height && frames[t][rh].z() < height;
    const bool moving = horizontal(lh) > step && horizontal(rh) > step;
    if (low && moving) ++skating;
  }
  return static_cast<double>(skating) / static_cast<double>(frames.size() - 1);
}

double boneDeformation(const std::vector<std::vector<Eigen::Vector3d>>& joints) {
  static const int kBones[8][2] = {{18, 20}, {16, 18}, {17, 19}, {19, 21},
                                   {1, 4},   {4, 7},   {2, 5},   {5, 8}};
  if (joints.empty()) return 0;
  double total = 0;
  const double n = static_cast<double>(joints.size());
  for (const auto& b : kBones) {
    double mean = 0, var = 0;
    for (const auto& f : joints) mean += (f[b[0]] - f[b[1]]).norm();
    mean /= n;
    for (const auto& f : joints) {
      const double e = (f[b[0]] - f[b[1]]).norm() - mean;
      var += e * e;
    }
    total += std::sqrt(var / n);
  }
  return total;
}

}  // namespace mojo::engine
