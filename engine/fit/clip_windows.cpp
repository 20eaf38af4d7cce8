#include "engine/fit/clip_windows.h"

#include <algorithm>
#include <cmath>

#include "engine/dataset/dataset_assembly.h"
#include "engine/dataset/window_cutting.h"

namespace mojo::engine {

Expected<MotionDataset> prepareClipWindows(
    const std::string& clip_path, const ClipWindowsInputs& inputs, PrepareOptions options,
    const std::function<void(const PrepareProgress&)>& progress, const std::atomic<bool>* cancel) {
  if (!inputs.model || inputs.layouts.empty())
    return Error("prepareClipWindows: a body model and a marker layout are needed");
  PrepareInputs in;
  in.model = inputs.model;
  in.model_path = inputs.model_path;
  in.model_hash = inputs.model_hash;
  in.layouts = inputs.layouts;
  MOJO_ASSIGN_OR_RETURN(in.clips, discoverClips({clip_path}));
  if (in.clips.empty()) return Error(clip_path + ": no motion file found");
  in.clips.resize(1);
  in.split.rules.clear();
  in.split.unmatched = "train";
  options.stride = 1;
  options.mirror = false;
  options.partial_futures = true;
  options.refuse_degenerate_shapes = false;
  MOJO_ASSIGN_OR_RETURN(auto d, prepareDataset(in, options, progress, cancel));
  if (d.numWindows() == 0)
    return Error(clip_path + ": " +
                 (d.skipped.empty() ? std::string("no window") : d.skipped[0].second));
  return d;
}

Expected<MotionDataset> takeWindows(const Take& take, const ClipWindowsInputs& inputs,
                                    PrepareOptions options) {
  if (!inputs.model || inputs.layouts.empty())
    return Error("takeWindows: a body model and a marker layout are needed");
  MOJO_RETURN_IF_ERROR(take.validate());
  if (take.numBodyJoints() != inputs.model->numJoints())
    return Error("take: its bodies have " + std::to_string(take.numBodyJoints()) +
                 " joints; the body model has " + std::to_string(inputs.model->numJoints()));
  if (static_cast<int>(take.betas.size()) > inputs.model->numShapes())
    return Error("take: " + std::to_string(take.betas.size()) +
                 " shape values; the body model has " + std::to_string(inputs.model->numShapes()));
  if (std::abs(take.fps - options.fps) > 1e-6)
    return Error("take: at " + std::to_string(take.fps) + " fps; the model's windows are at " +
                 std::to_string(options.fps));
  if (take.frames() < options.past_frames)
    return Error("take: " + std::to_string(take.frames()) + " frames; a history needs " +
                 std::to_string(options.past_frames));
  options.stride = 1, options.mirror = false, options.partial_futures = true;
  options.ground = "recorded";
  PrepareInputs in;
  in.model = inputs.model;
  in.model_path = inputs.model_path;
  in.model_hash = inputs.model_hash;
  in.layouts = inputs.layouts;
  std::vector<dataset::ClipWork> work(1);
  dataset::ClipWork& w = work[0];
  w.source.path = "take";
  w.split = "train";
  w.source_fps = take.fps;
  w.source_frames = take.frames();
  w.targets.family = "take";
  w.group = 0;
  w.fit.betas = take.betas;
  w.fit.betas.resize(inputs.model->numShapes(), 0.0);
  for (int f = 0; f < take.frames(); ++f) {
    BodyPose p = take.bodyAt(f);
    p.betas = w.fit.betas;
    w.fit.poses.push_back(std::move(p));
  }
  std::vector<int> ids;
  for (const auto* l : in.layouts)
    ids.insert(ids.end(), l->vertex_ids.begin(), l->vertex_ids.end());
  MOJO_RETURN_IF_ERROR(dataset::makeWindows(options, in, ids, nullptr, &w));
  if (w.windows.empty()) return Error("take: no window (a glitch in every history)");
  return dataset::assembleDataset(in, options, &work, {0.0});
}

int windowStartingPredictionAt(const MotionDataset& d, int frame) {
  for (int w = 0; w < d.numWindows(); ++w) {
    if (d.window_start[w] == frame - d.past_frames) return w;
  }
  return -1;
}

int recordedFutureFrames(const MotionDataset& d, int window) {
  if (window < 0 || window >= d.numWindows()) return 0;
  const int clip = d.window_clip[window];
  const int frames = clip >= 0 && clip < static_cast<int>(d.clips.size()) ? d.clips[clip].frames
                                                                          : d.windowFrames();
  const int recorded = frames - d.window_start[window] - d.past_frames;
  return std::max(0, std::min(d.future_frames, recorded));
}

}  // namespace mojo::engine
