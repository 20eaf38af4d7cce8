// `mojo prepare` as a job: clips -> retargeted body per frame (one shape per skeleton, i.e. per
// performer) -> markers of every layout and the 22 joints -> resampled to the dataset rate by the
// true frame rate -> windows of past + future frames (stride option) -> the canonical frame of
// each window from its first frame -> optional left/right mirrored copies -> a MotionDataset.
// Parallel over clips on a thread pool; bad clips (unreadable, glitched beyond repair, unknown
// skeleton, too short, badly retargeted) are skipped with a reason, never fatal.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/retarget.h"
#include "engine/io/error.h"
#include "engine/motion/clip_discovery.h"
#include "engine/motion/dataset_split.h"
#include "engine/motion/motion_dataset.h"

namespace mojo::engine {

struct PrepareOptions {
  double fps = 15;         // dataset frame rate (frames per second)
  int past_frames = 15;    // observed frames per window
  int future_frames = 45;  // predicted frames per window
  int stride = 0;          // frames between window starts; 0 = the window length (no overlap)
  bool mirror = false;     // add a left/right mirrored copy of every window
  // Also store every clip (and mirrored copy) whole as a sequence, for windows drawn at random
  // start frames and time scales during training (motion_dataset.h).
  bool sequences = true;
  // Body-shape augmentation: every training-split clip (and its mirrored copy) is also stored
  // as this many extra sequences, each the same motion on another training performer's fitted
  // body (the same joint rotations; the root's path scaled by the ratio of the two bodies'
  // pelvis heights, so strides follow the legs). Only sequences: the fixed windows, validation
  // and test stay the performers' own bodies. Needs `sequences`.
  int shape_copies = 0;
  int threads = 0;               // 0 = all cores
  std::string units = "auto";    // length unit of the clips (see mojo info)
  double source_fps = 0;         // > 0: the clips' true frame rate (overrides files and tables)
  std::string amass_model;       // body model file that AMASS .npz clips are evaluated with
  double max_mean_error = 0.05;  // metres: clips retargeted worse are skipped
  double max_marker_jump = 1.0;  // metres per frame: windows with a larger jump are dropped
  // Metres per frame^2 (at the dataset fps): windows where a marker's second difference exceeds
  // this are dropped (0.75 m at 15 fps = 170 m/s^2, far above human limb accelerations: these are
  // glitches of the source capture, a joint jumping away for a frame).
  double max_marker_accel = 0.75;
  // The ground of each clip: "clip" = the 2nd percentile over frames of the lowest marker (the
  // soles touch z = 0 in the canonical frame even when a source's floor is not at its origin),
  // "recorded" = the source's own z = 0.
  std::string ground = "clip";
  // Also cut the windows whose future runs past the clip's end, down to a history that ends on
  // the clip's last frame (prediction from any frame: prepareClipWindows sets it; never in a
  // dataset file). A clip then needs only past_frames frames; the frames past the end hold the
  // last recorded frame, and recordedFutureFrames (clip_windows.h) says how many are recorded;
  // a window is then dropped for a capture glitch in its history only (max_marker_jump,
  // max_marker_accel), not in its recorded future.
  bool partial_futures = false;
  // Skip a performer whose shape fit slid into the shape-vs-bone-scale ambiguity (two or more
  // bone-group scales at their lower bound, the body shrunk to match: dataset_builder.cpp
  // degenerateScales). prepareClipWindows keeps such a clip (a prediction still runs on it).
  bool refuse_degenerate_shapes = true;
  RetargetOptions retarget;
  Status validate() const;
  int windowFrames() const { return past_frames + future_frames; }
  // The fewest frames a clip needs at the dataset fps: a window, or a history with partial_futures.
  int minimumClipFrames() const { return partial_futures ? past_frames : windowFrames(); }
  int windowStride() const { return stride > 0 ? stride : windowFrames(); }
  std::string toJson() const;  // every option, for the dataset's metadata
};

struct PrepareInputs {
  const BodyModel* model = nullptr;
  std::string model_path;                    // recorded in the metadata with the file's hash
  std::string model_hash;                    // fnv1a64Hex of the model file
  std::vector<const MarkerLayout*> layouts;  // at least one
  std::vector<DiscoveredClip> clips;
  SplitRules split = SplitRules::sharedMocapDefault();
};

struct PrepareProgress {
  std::string stage;  // "reading", "shapes", "fitting", "copies"
  int done = 0, total = 0;
  int windows = 0, skipped = 0;  // so far
};

// `progress` is called (serialised, from any worker) after each item; `cancel` is polled between
// items: when it becomes true the job stops and returns an error saying so.
Expected<MotionDataset> prepareDataset(
    const PrepareInputs& inputs, const PrepareOptions& options,
    const std::function<void(const PrepareProgress&)>& progress = {},
    const std::atomic<bool>* cancel = nullptr);

}  // namespace mojo::engine
