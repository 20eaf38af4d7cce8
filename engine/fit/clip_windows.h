// One clip prepared for prediction: retargeted onto the body and cut into windows at every start
// frame (stride 1), as `mojo prepare` would, in memory. Used by `mojo predict CLIP --frame N`,
// `mojo render` and the Studio.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "engine/fit/dataset_builder.h"

namespace mojo::engine {

struct ClipWindowsInputs {
  const BodyModel* model = nullptr;
  std::string model_path, model_hash;
  std::vector<const MarkerLayout*> layouts;  // at least one
};

// Every window of the clip (BVH, ASF/AMC, AMASS .npz with options.amass_model); options.stride
// is forced to 1 and no split rules apply. Errors name the clip and why no window exists
// (too short, unreadable, badly retargeted).
Expected<MotionDataset> prepareClipWindows(
    const std::string& clip_path, const ClipWindowsInputs& inputs, PrepareOptions options,
    const std::function<void(const PrepareProgress&)>& progress = {},
    const std::atomic<bool>* cancel = nullptr);

// The window whose first predicted frame is `frame` (dataset fps), or -1.
int windowStartingPredictionAt(const MotionDataset& d, int frame);

}  // namespace mojo::engine
