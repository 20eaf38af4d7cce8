// The neighbour futures of DLow's optional loss term (DlowOptions::neighbours): for each window
// of a batch, the futures of up to M other windows of the same set whose last observed frame is
// within a radius of its own (MMADE's test of "starts alike", docs/evaluation.md).
#pragma once

#include <torch/torch.h>

#include "model/dlow.h"

namespace mojo::model {

// windows [N, T, D] (canonical frame, m), idx [B] int64 rows of it (the batch), T = past +
// future. Neighbours of row idx[b]: the other rows r != idx[b] with |w[r, past - 1] - w[idx[b],
// past - 1]| <= radius (whole-frame norm), the nearest first, at most `count`. Returns futures
// [future, B, count, D] (zeros in unused slots) and mask [B, count] (1 for a neighbour).
DlowNeighbours findNeighbours(const torch::Tensor& windows, const torch::Tensor& idx, int past,
                              int future, int count, double radius);

}  // namespace mojo::model
