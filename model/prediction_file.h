// Writing a prediction file (`mojo predict --out PRED.npz`; the format: docs/prediction.md):
// the meta JSON and the arrays of a PredictionResult with its history, recorded future and
// canonical frame. The reader of the fitted bodies is engine/export/prediction_file.h (it has
// no LibTorch dependency, so the fuzz build reads what this writes). Torch-free interface.
#pragma once

#include <string>
#include <vector>

#include "engine/body/marker_layout.h"
#include "engine/io/npz.h"
#include "model/predictor.h"

namespace mojo::model {

// Where a prediction comes from and what it was predicted with, for its meta record.
struct PredictionSource {
  std::string model_path;  // the model file as given
  std::string body_path, body_hash;
  std::string layout_name;     // "CMU41", ...
  std::string description;     // "clip.bvh frame 40", "clip.bvh (dataset window 3)"
  std::vector<float> history;  // [P, M, 3] the observed markers, canonical frame, metres
  // [R, M, 3] the recorded future, same frame: R = F, or fewer (down to 0) when the clip ends
  // before the future does (a prediction from near or at its end).
  std::vector<float> truth;
  std::vector<double> canonical_rotation = std::vector<double>(9, 0.0);  // [3, 3] row-major
  std::vector<double> canonical_origin = std::vector<double>(3, 0.0);    // [3] metres
  double seconds_total = 0;  // the whole prediction, wall clock
};

// The file's members: meta, markers, history, ground_truth, marker_names, canonical_rotation,
// canonical_origin and, with projection, raw_markers, joints, poses, trans, betas, residuals,
// history_poses, history_trans. `info`: the model's; `layout`: its markers.
engine::NpzFile predictionNpz(const PredictionResult& result, const ModelInfo& info,
                              const engine::MarkerLayout& layout, const PredictionSource& source);

}  // namespace mojo::model
