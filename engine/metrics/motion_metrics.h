// The remaining metrics of docs/method.md section 7 (the reference's definitions): multimodal
// ADE/FDE, frequency spectra entropy, foot skating and bone deformation. Sequences are frame-major
// float arrays ([T * D] or [K * T * D]), metres.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace mojo::engine {

// Groups for MMADE/MMFDE: group[i] = every sequence j whose last observed frame (a D-vector) is
// within `threshold` (Euclidean, metres) of sequence i's; i itself included. last: [N * D].
std::vector<std::vector<int>> multimodalGroups(const std::vector<float>& last, int n, int dims,
                                               double threshold = 0.5);

// MMADE / MMFDE of one sample set: the mean over the group's futures of the min-over-k ADE
// (FDE). pred [K * T * D]; futures: the group's ground-truth futures, each [T * D].
void multimodalErrors(const float* pred, int K, int T, int D,
                      const std::vector<const float*>& futures, double* mmade, double* mmfde);

// Mean over the D signals of `count` sequences [count * T * D] of the entropy of their normalised
// power spectrum (|FFT_t|^2 + 1e-6, the T-point two-sided DFT), nats.
double spectrumEntropy(const float* sequences, int count, int T, int D);
// FSE as reported: (entropy of the generated - entropy of the ground truth) / T.
double frequencySpectraEntropy(const float* pred, int K, const float* gt, int T, int D);

// Foot-skating ratio of one future: frames t = 1..T of `frames` ([T + 1][M] marker positions,
// world coordinates, Z up, ground z = 0; frames[0] is the last observed frame) skate when both
// heels are within `height` of the ground and both moved more than `step` horizontally since the
// previous frame. Returns skating frames / T.
double footSkatingRatio(const std::vector<std::vector<Eigen::Vector3d>>& frames, int left_heel,
                        int right_heel, double height = 0.05, double step = 0.005);

// Bone deformation (BDF): the sum over the 8 limb bones (SMPL ids (18,20) (16,18) (17,19)
// (19,21) (1,4) (4,7) (2,5) (5,8)) of the standard deviation over frames (ddof 0) of the bone's
// length. joints: [T][22+] positions.
double boneDeformation(const std::vector<std::vector<Eigen::Vector3d>>& joints);

}  // namespace mojo::engine
