// One clip's state through the stages of `mojo prepare` (engine/fit/dataset_builder.cpp's
// prepareDataset): read and resampled (clip_reading.h), shaped and retargeted, cut into windows
// and whole sequences (window_cutting.h), gathered into the MotionDataset (dataset_assembly.h).
// Internal to the engine: app/ and model/ use engine/fit/dataset_builder.h.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/fit/retarget.h"
#include "engine/motion/canonical_frame.h"
#include "engine/motion/clip_discovery.h"

namespace mojo::engine::dataset {

// One window's arrays, in the dataset's layout (canonical frame of the window's first frame).
struct WindowData {
  std::vector<std::vector<float>> markers;  // per layout [T * M * 3]
  std::vector<float> joints, trans, poses;  // [T * 22 * 3], [T * 3], [T * 3 J]
  CanonicalFrame frame;
  int start = 0, source_first = 0, source_last = 0;
  bool mirrored = false;
  float max_jump = 0, max_accel = 0;  // metres per frame, metres per frame^2
};

// One copy (original or mirrored) of a clip's frames for the dataset's sequences.
struct SequenceWork {
  std::vector<std::vector<float>> markers;  // per layout [F * M * 3], world minus ground
  std::vector<float> joints;                // [F * 22 * 3]
  std::vector<std::int32_t> glitch;         // [F]
  bool mirrored = false;
  int shape = 0;  // 0: the performer's own body; k >= 1: shape copy k
};

struct ClipWork {
  DiscoveredClip source;
  std::string split;
  std::string skip;  // non-empty: skipped, with this reason
  std::vector<std::string> notes;
  double source_fps = 0;
  int source_frames = 0, first_source_frame = 0;
  RetargetTargets targets;
  std::string signature;
  int group = -1;  // skeleton group (performer), -1 before the shape stage
  RetargetResult fit;
  // The bodies (betas) of the clip's shape copies, [copies][S]: other training performers'.
  std::vector<std::vector<double>> copy_shapes;
  std::vector<WindowData> windows;
  std::vector<SequenceWork> sequences;
  int dropped_windows = 0;
  float largest_dropped_jump = 0;  // metres per frame
  double ground = 0;               // metres, world z of the clip's floor
};

// `v` with `digits` decimals, for skip reasons and notes.
inline std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace mojo::engine::dataset
