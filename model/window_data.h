// A dataset split as one tensor for the networks: [N, T, D] float32 windows of the chosen body
// representation ("CMU41" or any marker layout of the dataset: 3 x markers; "joints": the 22
// joints, D = 66; "joints+LAYOUT": both, joints first), canonical frame, metres.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/motion/motion_dataset.h"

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

// The D values of one frame of a representation from the dataset's arrays.
engine::Expected<int> representationDims(const engine::MotionDataset& dataset,
                                         const std::string& representation);

}  // namespace mojo::model
