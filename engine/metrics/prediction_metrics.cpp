#include "engine/metrics/prediction_metrics.h"

#include <algorithm>
#include <cmath>

namespace mojo::engine {

void perSampleErrors(const float* pred, const float* gt, int K, int T, int D,
                     std::vector<double>* ade, std::vector<double>* fde) {
  ade->assign(K, 0.0);
  fde->assign(K, 0.0);
  for (int k = 0; k < K; ++k) {
    double sum = 0, last = 0;
    for (int t = 0; t < T; ++t) {
      double s = 0;
      const float* p = pred + (static_cast<long>(k) * T + t) * D;
      const float* g = gt + static_cast<long>(t) * D;
      for (int d = 0; d < D; ++d) s += double(p[d] - g[d]) * double(p[d] - g[d]);
      sum += std::sqrt(s);
      if (t == T - 1) last = std::sqrt(s);
    }
    (*ade)[k] = sum / T;
    (*fde)[k] = last;
  }
}

SampleSetMetrics sampleSetMetrics(const float* pred, const float* gt, int K, int T, int D) {
  SampleSetMetrics m;
  std::vector<double> ade, fde;
  perSampleErrors(pred, gt, K, T, D, &ade, &fde);
  m.ade = *std::min_element(ade.begin(), ade.end());
  m.fde = *std::min_element(fde.begin(), fde.end());
  const long n = static_cast<long>(T) * D;
  double sum = 0;
  long pairs = 0;
  for (int i = 0; i < K; ++i) {
    for (int j = i + 1; j < K; ++j) {
      double s = 0;
      const float* a = pred + i * n;
      const float* b = pred + j * n;
      for (long e = 0; e < n; ++e) s += double(a[e] - b[e]) * double(a[e] - b[e]);
      sum += std::sqrt(s);
      ++pairs;
    }
  }
  m.diversity = pairs > 0 ? sum / pairs : 0.0;
  return m;
}

}  // namespace mojo::engine
