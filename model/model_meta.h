// A trained model file's metadata (the JSON stored in it, model/checkpoint.h) read and checked
// without LibTorch: the model's facts (ModelInfo), its CVAE options and, for a DLow model, the Q
// network's. The metadata must agree with itself (frames, marker count, fps); whether it
// agrees with the stored weights is checked when they are loaded (loadModelWeights).
#pragma once

#include <optional>
#include <string>

#include "engine/io/error.h"
#include "model/cvae_options.h"
#include "model/dlow_options.h"
#include "model/sampler.h"

namespace mojo::model {

struct ModelMeta {
  ModelInfo info;
  CvaeOptions cvae;
  std::optional<DlowOptions> dlow;  // kind "dlow"
};

// `path` names the file in messages.
engine::Expected<ModelMeta> parseModelMeta(const std::string& meta_json, const std::string& path);

}  // namespace mojo::model
