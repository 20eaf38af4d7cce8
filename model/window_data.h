// A dataset split as one tensor for the networks: [N, T, D] float32 windows of the chosen body
// representation ("CMU41" or any marker layout of the dataset: 3 x markers; "joints": the 22
// joints, D = 66; "joints+LAYOUT": both, joints first), canonical frame, metres.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/motion/motion_dataset.h"
#include "model/source_weights.h"

namespace mojo::model {

struct WindowData {
  torch::Tensor windows;  // [N, T, D]
  int dims = 0;
  std::string layout;                     // the marker layout used ("" for joints only)
  std::vector<std::string> marker_names;  // its markers
  std::vector<std::string> clips;         // the clips the windows come from
  std::vector<int> window_index;          // [N] index of each window in the dataset
};

engine::Expected<WindowData> windowData(const engine::MotionDataset& dataset,
                                        const std::string& representation, const std::string& split,
                                        bool use_mirrored);

// Windows drawn at random start frames (and time scales) from a dataset's sequences
// (motion_dataset.h), put in the canonical frame of their first frame exactly as `mojo prepare`
// puts its fixed windows (canonical_frame.h): the training data of `"windows": "random"`.
struct WindowDrawOptions {
  int count = 0;  // windows per draw
  // Time scale s, drawn log-uniformly from [min_scale, max_scale] per window: frame t of the
  // window is the sequence at frame start + s t, linearly interpolated (s > 1: faster motion).
  double min_scale = 1, max_scale = 1;
  engine::Status validate() const;
};

// What one source weight matched in a sampler's split.
struct SourceShare {
  SourceWeight weight;
  int sequences = 0;  // sequences of the split whose clip it weighs (mirrored, copies included)
  long frames = 0;    // their frames
  double share = 0;   // the expected share of drawn start frames, 0 to 1
};

class WindowSampler {
 public:
  // The sequences of `split` (mirrored copies when use_mirrored, body-shape copies when
  // use_shape_copies); an error when the dataset has none (a dataset made with --no-sequences
  // or by an older mojo prepare). `weights` weigh the sequences by their clip's path
  // (source_weights.h); a weight of 0 leaves the clip out. An error when a pattern would weigh
  // nothing (it matches no clip of the split, as a typo would; an earlier pattern takes every
  // clip it matches; no window fits in its clips) or every clip weighs 0. `loop_seconds` > 0:
  // each sequence that ends in a walk or run (findLocomotionLoop with its default options, on
  // the sequence's joints) is carried on by this many seconds of its last gait cycle
  // (extendByLoop; the frames after the cycle's end are replaced).
  static engine::Expected<WindowSampler> create(const engine::MotionDataset& dataset,
                                                const std::string& representation,
                                                const std::string& split, bool use_mirrored,
                                                bool use_shape_copies = true,
                                                const std::vector<SourceWeight>& weights = {},
                                                double loop_seconds = 0);
  int dims() const { return dims_; }
  int windowFrames() const { return frames_; }
  int sequences() const { return static_cast<int>(first_.size()); }
  // The dataset's index (MotionDataset::sequences) of the sampler's sequence q.
  int datasetSequence(int q) const { return dataset_sequence_[q]; }
  // Per weight given to create: what it matched.
  const std::vector<SourceShare>& sourceShares() const { return shares_; }
  // Sequences carried on by a locomotion loop, and the frames that added (after the frames
  // each loop replaced).
  int loopedSequences() const { return looped_sequences_; }
  long loopedFrames() const { return looped_frames_; }
  // The clips (paths as the dataset records them) of those sequences, in dataset order, each once.
  const std::vector<std::string>& loopedClips() const { return looped_clips_; }
  // Start frames at which a window of time scale `scale` fits without covering a glitch.
  long validStarts(double scale) const;
  // [count, T, D] float32 windows, a function of the seed alone. Start frames are drawn
  // uniformly over the sequences' frames (each frame times its clip's weight) until one fits.
  // `drawn`, when given, receives the dataset's sequence index of each window ([count]).
  engine::Expected<torch::Tensor> draw(const WindowDrawOptions& options, std::uint64_t seed,
                                       std::vector<int>* drawn = nullptr) const;

 private:
  bool fits(int sequence, int start, double scale) const;
  long validStartsIn(int sequence, double scale) const;  // validStarts of one sequence
  int dims_ = 0, frames_ = 0;
  bool joints_ = false;
  int markers_ = 0;
  std::vector<float> values_;          // [S, D] world frame minus ground (joints first)
  std::vector<float> hips_;            // [S, 3, 3] pelvis, left hip, right hip
  std::vector<int> first_, length_;    // per sequence, into the frames above
  std::vector<int> glitches_before_;   // [S + Q] per sequence prefix counts of glitches
  std::vector<int> glitch_base_;       // per sequence, into glitches_before_
  std::vector<long> cumulative_;       // [Q + 1] frames before each sequence
  std::vector<int> dataset_sequence_;  // [Q] index in the dataset
  // Weighted draws (weighted_): [Q] the weight of each sequence, [Q + 1] weighted frames
  // before each sequence. Unweighted draws keep the integer arithmetic above (the same windows
  // as before source weights existed, so older runs resume exactly).
  bool weighted_ = false;
  std::vector<double> weight_, weighted_cumulative_;
  std::vector<SourceShare> shares_;
  int looped_sequences_ = 0;
  long looped_frames_ = 0;
  std::vector<std::string> looped_clips_;
};

}  // namespace mojo::model
