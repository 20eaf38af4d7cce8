// The orthonormal DCT-II basis of MOJO's latent space (docs/method.md section 3).
// D[k, n] = c_k cos(pi (2n + 1) k / (2N)), c_0 = sqrt(1/N), c_k = sqrt(2/N); rows are frequency
// bands, columns time steps. Forward: X = D x (time -> bands); inverse: x = D^T X.
#pragma once

#include <torch/types.h>

namespace mojo::model {

// [n, n] tensor of the given dtype; n >= 1.
torch::Tensor dctMatrix(int64_t n, torch::Dtype dtype = torch::kFloat32);

// Frequency of band k in Hz for a sequence of n frames at `fps`: k * fps / (2 n).
double dctBandFrequency(int64_t k, int64_t n, double fps);

}  // namespace mojo::model
