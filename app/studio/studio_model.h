// What a prediction needs besides the clip: the body model (and its file hash), the marker layout
// the network was trained with, the projection's pose prior and the loaded Predictor. Loaded
// together (slow: run it on the worker thread) and then shared read-only.
#pragma once

#include <memory>
#include <string>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/body/skinned_mesh_lod.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/error.h"
#include "model/predictor.h"

namespace mojo::app {

struct StudioModelPaths {
  std::string model;  // empty: engine::defaultModelPath()
  std::string body;   // empty: <assets>/body/mojo_body.npz
  std::string prior;  // empty: <assets>/prior/mojo_body_pose_prior.json; "none": no prior
};

// The folder of shipped assets (MOJO_ASSETS_DIR at build time, or $MOJO_ASSETS when set).
std::string assetsDir();

struct StudioModel {
  std::string model_path, body_path, prior_path, body_hash;
  engine::BodyModel body;
  engine::MarkerLayout layout;
  engine::PosePrior prior;  // empty when prior_path is "none"
  bool has_prior = false;
  std::unique_ptr<model::Predictor> predictor;
  // The coarse display mesh of the body (skinned_mesh_lod.h), planned once at load on the mean
  // shape and applied to every shape's mesh: the viewport's overlaid samples.
  engine::MeshLod display_lod;
  const model::ModelInfo& info() const { return predictor->info(); }
  // The projection options of `mojo predict` (learned prior at weight 1e-3, limits 0.1).
  model::PredictOptions predictOptions() const;

  static engine::Expected<std::shared_ptr<const StudioModel>> load(const StudioModelPaths& paths);
};

}  // namespace mojo::app
