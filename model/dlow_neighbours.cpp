#include "model/dlow_neighbours.h"

#include <limits>

namespace mojo::model {

DlowNeighbours findNeighbours(const torch::Tensor& windows, const torch::Tensor& idx, int past,
                              int future, int count, double radius) {
  torch::NoGradGuard no_grad;
  const int64_t N = windows.size(0), B = idx.size(0), D = windows.size(2);
  const int64_t M = std::min<int64_t>(count, std::max<int64_t>(N - 1, 0));
  DlowNeighbours out;
  out.futures = torch::zeros({future, B, count, D}, windows.options());
  out.mask = torch::zeros({B, count}, windows.options());
  if (M == 0 || B == 0) return out;
  const auto last = windows.select(1, past - 1);  // [N, D]
  auto d = torch::cdist(last.index_select(0, idx).unsqueeze(0), last.unsqueeze(0)).squeeze(0);
  d.scatter_(1, idx.unsqueeze(1), std::numeric_limits<float>::infinity());  // not itself
  const auto [dist, rows] = d.topk(M, 1, /*largest=*/false);                // [B, M], nearest first
  const auto keep = dist.le(radius).to(windows.dtype());                    // [B, M]
  const auto fut = windows.slice(1, past, past + future);                   // [N, F, D]
  const auto picked = fut.index_select(0, rows.reshape({-1})).view({B, M, future, D});
  out.futures.slice(2, 0, M).copy_(picked.permute({2, 0, 1, 3}) * keep.view({1, B, M, 1}));
  out.mask.slice(1, 0, M).copy_(keep);
  return out;
}

}  // namespace mojo::model
