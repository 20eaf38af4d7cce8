#include "model/dct_basis.h"

#include <torch/torch.h>

#include <cmath>

namespace mojo::model {

torch::Tensor dctMatrix(int64_t n, torch::Dtype dtype) {
  TORCH_CHECK(n >= 1, "dctMatrix: n must be >= 1, got ", n);
  auto d = torch::empty({n, n}, torch::kFloat64);
  auto a = d.accessor<double, 2>();
  const double pi = 3.14159265358979323846;
  for (int64_t k = 0; k < n; ++k) {
    double c = k == 0 ? std::sqrt(1.0 / n) : std::sqrt(2.0 / n);
    for (int64_t t = 0; t < n; ++t) a[k][t] = c * std::cos(pi * (2 * t + 1) * k / (2.0 * n));
  }
  return d.to(dtype);
}

double dctBandFrequency(int64_t k, int64_t n, double fps) { return k * fps / (2.0 * n); }

}  // namespace mojo::model
