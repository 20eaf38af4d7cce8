// Sample-set metrics of one test sequence (docs/method.md section 7, the reference's exact
// definitions). pred: K samples of T frames of D values ([K * T * D], sample-major, metres,
// canonical frame); gt: [T * D].
//   Diversity (APD): mean over the K(K-1)/2 pairs of |pred_i - pred_j| over the whole flattened
//   sequence (T * D values).
//   ADE: min over k of (1/T) sum_t |pred_kt - gt_t|, |.| the norm of the frame's D-vector.
//   FDE: min over k of |pred_k,T-1 - gt_T-1|.
#pragma once

#include <vector>

namespace mojo::engine {

struct SampleSetMetrics {
  double diversity = 0, ade = 0, fde = 0;
};

// K >= 1 (diversity is 0 for K = 1), T >= 1, D >= 1.
SampleSetMetrics sampleSetMetrics(const float* pred, const float* gt, int K, int T, int D);

// Per-sample ADE and FDE (for the multimodal variants): ade[k], fde[k].
void perSampleErrors(const float* pred, const float* gt, int K, int T, int D,
                     std::vector<double>* ade, std::vector<double>* fde);

}  // namespace mojo::engine
