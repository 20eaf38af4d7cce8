// Everything a prediction needs besides the history, loaded once: the trained model's Predictor,
// the body model it was trained on (and its file hash), the marker layout it predicts and the
// projection's learned pose prior. `mojo predict`, `mojo continue` and the Studio (StudioModel)
// load through here. The model file's facts are read first without LibTorch (readModelInfo), so
// the body is chosen before the network is loaded, and the network is loaded once.
// Torch-free interface.
#pragma once

#include <memory>
#include <string>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/error.h"
#include "model/predictor.h"

namespace mojo::model {

// The facts a model file records (layout, frames, fps, body hash, ...), without LibTorch.
engine::Expected<ModelInfo> readModelInfo(const std::string& model_path);

struct PredictionKitPaths {
  std::string model;  // empty: engine::defaultModelPath()
  std::string body;   // empty: the shipped body whose hash the model records
  std::string prior;  // empty: the body's assets/prior/<body>_pose_prior.json if any; "none"
};

struct PredictionKit {
  PredictionKit() = default;
  PredictionKit(const PredictionKit&) = delete;  // the Predictor points at `body`
  PredictionKit& operator=(const PredictionKit&) = delete;
  virtual ~PredictionKit() = default;

  std::string model_path, body_path, prior_path, body_hash;  // prior_path "none": isotropic
  engine::BodyModel body;
  engine::MarkerLayout layout;
  engine::PosePrior prior;  // empty unless has_prior
  bool has_prior = false;
  std::unique_ptr<Predictor> predictor;

  const ModelInfo& info() const { return predictor->info(); }
  // The defaults of every front end: PredictOptions' with, when there is a prior, the learned
  // prior at engine::kLearnedPriorWeight and the joint limits at 0.1. The options point at
  // `prior`: the kit outlives them.
  PredictOptions predictOptions() const;

  // Fills `kit` (which stays where it is: the Predictor points at its body).
  static engine::Status load(const PredictionKitPaths& paths, PredictionKit* kit);
};

}  // namespace mojo::model
