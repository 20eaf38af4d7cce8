// What a prediction needs besides the clip (model/prediction_kit.h: the Predictor, its body and
// hash, layout and pose prior) and the body's display mesh. Loaded together (slow: run it on the
// worker thread) and then shared read-only.
#pragma once

#include <memory>
#include <string>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/body/skinned_mesh_lod.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/error.h"
#include "model/prediction_kit.h"

namespace mojo::app {

using StudioModelPaths = model::PredictionKitPaths;

// The folder of shipped assets (MOJO_ASSETS_DIR at build time, or $MOJO_ASSETS when set).
std::string assetsDir();

// The prediction kit (model/prediction_kit.h) and what only the Studio draws with.
struct StudioModel : model::PredictionKit {
  // The coarse display mesh of the body (skinned_mesh_lod.h), planned once at load on the mean
  // shape and applied to every shape's mesh: the viewport's overlaid samples.
  engine::MeshLod display_lod;

  static engine::Expected<std::shared_ptr<const StudioModel>> load(const StudioModelPaths& paths);
};

}  // namespace mojo::app
