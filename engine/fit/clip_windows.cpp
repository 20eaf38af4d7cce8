#include "engine/fit/clip_windows.h"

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
  MOJO_ASSIGN_OR_RETURN(auto d, prepareDataset(in, options, progress, cancel));
  if (d.numWindows() == 0)
    return Error(clip_path + ": " +
                 (d.skipped.empty() ? std::string("no window") : d.skipped[0].second));
  return d;
}

int windowStartingPredictionAt(const MotionDataset& d, int frame) {
  for (int w = 0; w < d.numWindows(); ++w) {
    if (d.window_start[w] == frame - d.past_frames) return w;
  }
  return -1;
}

}  // namespace mojo::engine
