// Trivial predictors every learned model must beat (docs/evaluation.md, "Baselines"): each turns
// a history of P frames of N points (canonical frame: z up, the body faces +y at the history's
// first frame; metres) into K futures of F frames at `fps`, laid out like a model's samples
// ([K * F * N * 3], sample-major).
//   zero_velocity       K = 1: the last observed frame held.
//   constant_velocity   K = 1: every coordinate continues at its last observed frame step.
//   rigid_velocity      K = 1: the last observed frame translated at the point centroid's
//                       horizontal velocity over the last 5 observed frames.
//   rigid_translations  K = 50: the last observed frame translated along 7 headings (0, +-45,
//                       +-90, +-135 degrees from +y) at 7 speeds (0.25, 0.5, 0.75, 1, 1.5, 2,
//                       3 m/s), plus standing still.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct BaselineFutures {
  int samples = 0, frames = 0, dims = 0;
  std::vector<float> futures;  // [K * F * D]
};

// The names above, in order.
const std::vector<std::string>& baselineNames();

// history: [P * D], D = 3 N. Errors for an unknown name, D not a multiple of 3, P < 6 where the
// baseline needs 6 frames, non-finite values.
Expected<BaselineFutures> predictBaseline(const std::string& name,
                                          const std::vector<float>& history, int past_frames,
                                          int dims, int future_frames, double fps);

}  // namespace mojo::engine

namespace mojo::engine {

// Horizontal travel (metres): the distance in the ground plane (x, y) between the centroids of
// the points of two frames of D = 3 N values.
double horizontalTravel(const float* from, const float* to, int dims);

struct TravelStats {
  double recorded = 0;                  // the recording's travel over the future
  double median = 0, p25 = 0, p75 = 0;  // of the samples' travels
};

// Travel from the last observed frame over the F future frames, of the truth gt [F * D] and of
// K samples pred [K * F * D].
TravelStats futureTravel(const float* last_observed, const float* gt, const float* pred, int K,
                         int F, int D);

}  // namespace mojo::engine
