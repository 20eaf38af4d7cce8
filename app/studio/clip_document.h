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
#include "engine/export/take_file.h"
#include "engine/fit/dataset_builder.h"
#include "engine/motion/motion_dataset.h"

namespace mojo::app {

struct ClipDocument {
  std::string path;
  bool from_dataset = false;  // a prepared dataset (.npz with windows) rather than a mocap clip
  // A take (a take file, or made by keeping futures: engine/export/take_file.h): its frames are
  // cut into windows as a clip's are (engine/fit/clip_windows.h takeWindows); null otherwise.
  std::shared_ptr<const engine::Take> take;
  engine::MotionDataset data;
  int layout_index = 0;  // the model's layout in data.layouts
  std::string summary;   // "walk.bvh: 481 frames at 60 fps, 29 joints, 1.73 m, 61 windows"

  int numWindows() const { return data.numWindows(); }
  int windowFrames() const { return data.windowFrames(); }  // past + future
  int pastFrames() const { return data.past_frames; }
  int markers() const;
  // The window whose prediction starts at clip frame `start` (15 fps; -1: the middle one; -2:
  // the last, whose history ends on the clip's last frame), else the nearest that exists (a
  // window whose history holds a capture glitch is left out).
  int windowForStart(int start) const;
  int predictionStart(int window) const { return data.window_start[window] + data.past_frames; }
  // Markers of a window, canonical frame (Z up): [P * M * 3] and [F * M * 3].
  std::vector<float> history(int window) const;
  // [R * M * 3]: the recorded future, R = recordedFutureFrames(window) (the frames past a
  // clip's end are not part of it).
  std::vector<float> truth(int window) const;
  // How many future frames of the window the clip recorded (future frames for a whole window,
  // fewer down to 0 near and at the clip's end).
  int recordedFutureFrames(int window) const;
  const float* markersAt(int window, int frame) const;  // [M * 3] of window frame 0..T-1
  // The retargeted body of a window frame and the window's shape, in the window's canonical
  // frame turned Y up (the frame the predictor's bodies are in; the dataset stores world poses).
  engine::BodyPose bodyAt(int window, int frame) const;
  std::vector<float> canonical_trans,
      canonical_root;  // [N, T, 3] each: translation, root axis-angle
  // The observed frames' bodies of a window (bodyAt of frames 0 .. P - 1, each through `edit`
  // when given) and their shape: what a prediction continues from (model/predictor.h).
  model::ObservedBodies observedBodies(
      int window, const std::function<engine::BodyPose(const engine::BodyPose&)>& edit = {}) const;
  // The clip's frames before `start` (15 fps) as a take, or the take itself cut there.
  engine::Expected<engine::Take> takeUpTo(int start, const engine::BodyModel& body) const;

  static engine::Expected<std::shared_ptr<const ClipDocument>> load(
      const std::string& path, const StudioModel& model, const engine::PrepareOptions& options = {},
      const std::function<void(const engine::PrepareProgress&)>& progress = {},
      const std::atomic<bool>* cancel = nullptr);
  // A take as a document (`path` names it: the file, or "" for one made in the Studio).
  static engine::Expected<std::shared_ptr<const ClipDocument>> fromTake(
      std::shared_ptr<const engine::Take> take, const std::string& path, const StudioModel& model);
};

}  // namespace mojo::app
