// One clip prepared for prediction: retargeted onto the body and cut into windows at every start
// frame (stride 1), as `mojo prepare` would, in memory. Used by `mojo predict CLIP --frame N`,
// `mojo render` and the Studio.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "engine/export/take_file.h"
#include "engine/fit/dataset_builder.h"

namespace mojo::engine {

struct ClipWindowsInputs {
  const BodyModel* model = nullptr;
  std::string model_path, model_hash;
  std::vector<const MarkerLayout*> layouts;  // at least one
};

// Every window of the clip (BVH, ASF/AMC, AMASS .npz with options.amass_model); options.stride
// is forced to 1, options.partial_futures to true (a clip needs one history, and the last
// window's history ends on the clip's last frame) and no split rules apply. Errors name the clip
// and why no window exists (too short, unreadable, badly retargeted).
Expected<MotionDataset> prepareClipWindows(
    const std::string& clip_path, const ClipWindowsInputs& inputs, PrepareOptions options,
    const std::function<void(const PrepareProgress&)>& progress = {},
    const std::atomic<bool>* cancel = nullptr);

// A take's frames (engine/export/take_file.h: its bodies, world Y up, the floor at y = 0) cut
// into windows as prepareClipWindows cuts a clip, without retargeting: its bodies are the
// retargeted bodies; the ground stays the take's (y = 0), so a window's canonical frame is the
// one model/take_builder.h's takeHistory makes. The take must be of inputs.model's joints and
// options.fps; options.past_frames / future_frames set the windows.
Expected<MotionDataset> takeWindows(const Take& take, const ClipWindowsInputs& inputs,
                                    PrepareOptions options);

// The window whose first predicted frame is `frame` (dataset fps), or -1.
int windowStartingPredictionAt(const MotionDataset& d, int frame);

// How many of window w's future frames the clip recorded: future_frames for a whole window,
// fewer (down to 0) when the window's future runs past its clip's end (partial futures).
int recordedFutureFrames(const MotionDataset& d, int window);

}  // namespace mojo::engine
