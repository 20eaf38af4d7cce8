// MOJO model files: a LibTorch archive holding the weights (and, for training checkpoints, the
// Adam state) plus a JSON text of metadata, with a .json copy of the metadata beside it. Written
// atomically (temporary file + rename).
#pragma once

#include <torch/torch.h>

#include <string>

#include "engine/io/error.h"

namespace mojo::model {

// The metadata (JSON) of a model file: {"format": "mojo-model", "version": 1, "kind": "cvae" or
// "dlow", "cvae": CvaeOptions, "dlow": DlowOptions, "representation", "layout", "marker_names",
// "body_model_hash", "fps", "past_frames", "future_frames", "epoch", "step", "config", "data",
// "validation"}. Modules are stored under names ("model", and "cvae" in a DLow file).

// Saves `modules` (name -> module) and optionally the optimizer into `path`.
engine::Status saveModelFile(
    const std::string& path, const std::string& meta_json,
    const std::vector<std::pair<std::string, const torch::nn::Module*>>& modules,
    torch::optim::Optimizer* optimizer = nullptr);

engine::Expected<std::string> readModelMeta(const std::string& path);  // the JSON text

// Loads the named module's weights (and the optimizer's state when given and present).
engine::Status loadModelWeights(const std::string& path, const std::string& name,
                                torch::nn::Module* module,
                                torch::optim::Optimizer* optimizer = nullptr);

}  // namespace mojo::model
