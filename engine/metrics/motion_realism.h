// Realism of a sample set beyond its distance to the recording: how much the futures move over
// time compared with how much recordings of the same kind of motion move (CMD), and how diverse
// the futures are compared with the recordings that start alike (APD against the multimodal
// ground truth). Sequences are frame-major float arrays ([K * T * D], D = 3 N), metres.
#pragma once

#include <vector>

namespace mojo::engine {

// BeLFusion's per-frame motion M_t of one sample set: for t = 1..T-1 the mean over the K samples
// and the N points of |x_{k,t} - x_{k,t-1}| (metres per frame). Returns [T - 1]; empty for T < 2.
std::vector<double> meanMotionPerFrame(const float* sequences, int K, int T, int D);

// Cumulative motion distribution distance of one category (BeLFusion's CMD): with M [T - 1] the
// category's mean motion per frame (meanMotionPerFrame averaged over its windows) and
// `reference` the ground truth's mean motion per frame (over its frames and windows),
// sum_{t=1}^{T-1} (T - t) |M_t - reference|. Errors early in the future weigh most (a future
// that stops at frame 5 costs more than one that stops at frame 40). Metres per frame.
double cumulativeMotionDistance(const std::vector<double>& motion, double reference);

// The mean of a per-frame motion curve (metres per frame); 0 when empty.
double meanOf(const std::vector<double>& values);

// APD of a set of futures given as pointers ([T * D] each): the mean over the pairs of
// |a - b| over the flattened sequences, 0 for fewer than two. The ground truth's multimodal APD
// of a window is this over its group's futures (motion_metrics.h multimodalGroups).
double averagePairwiseDistance(const std::vector<const float*>& futures, int T, int D);

}  // namespace mojo::engine
