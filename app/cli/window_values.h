// A dataset window's values in a model's representation (`mojo sample`, `mojo model-info`,
// `mojo calibrate-size`).
#pragma once

#include <vector>

#include "engine/io/error.h"
#include "engine/motion/motion_dataset.h"
#include "model/sampler.h"

namespace mojo::app {

// The D values per frame of dataset window w in the model's representation: [T * D], the
// window's canonical frame (joints first, then the markers of the model's layout).
engine::Expected<std::vector<float>> windowValues(const engine::MotionDataset& d, int w,
                                                  const model::ModelInfo& info);

}  // namespace mojo::app
