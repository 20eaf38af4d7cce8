// A clip opened in the Studio: its windows (every start frame, stride 1) retargeted onto the body
// with the markers of the model's layout, or one dataset file's windows. Immutable once loaded;
// the Studio asks for a new one when the user opens another file.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "app/studio/studio_model.h"
#include "engine/fit/dataset_builder.h"
#include "engine/motion/motion_dataset.h"

namespace mojo::app {

struct ClipDocument {
  std::string path;
  bool from_dataset = false;  // a prepared dataset (.npz with windows) rather than a mocap clip
  engine::MotionDataset data;
  int layout_index = 0;  // the model's layout in data.layouts
  std::string summary;   // "walk.bvh: 481 frames at 60 fps, 29 joints, 1.73 m, 61 windows"

  int numWindows() const { return data.numWindows(); }
  int windowFrames() const { return data.windowFrames(); }  // past + future
  int pastFrames() const { return data.past_frames; }
  int markers() const;
  // The window whose prediction starts at clip frame `start` (15 fps; -1: the middle one),
  // clamped to the windows that exist.
  int windowForStart(int start) const;
  int predictionStart(int window) const { return data.window_start[window] + data.past_frames; }
  // Markers of a window, canonical frame (Z up): [P * M * 3] and [F * M * 3].
  std::vector<float> history(int window) const;
  std::vector<float> truth(int window) const;
  const float* markersAt(int window, int frame) const;  // [M * 3] of window frame 0..T-1
  // The retargeted body of a window frame and the window's shape, in the window's canonical
  // frame turned Y up (the frame the predictor's bodies are in; the dataset stores world poses).
  engine::BodyPose bodyAt(int window, int frame) const;
  std::vector<float> canonical_trans,
      canonical_root;  // [N, T, 3] each: translation, root axis-angle

  static engine::Expected<std::shared_ptr<const ClipDocument>> load(
      const std::string& path, const StudioModel& model, const engine::PrepareOptions& options = {},
      const std::function<void(const engine::PrepareProgress&)>& progress = {},
      const std::atomic<bool>* cancel = nullptr);
};

}  // namespace mojo::app
