// Reading the fitted bodies of a prediction file (`mojo predict`, docs/prediction.md): the meta
// JSON and the arrays poses [K, F, 3J], trans [K, F, 3], betas [S], history_poses [P, 3J] and
// history_trans [P, 3]. Every array's type, shape and values are checked against the others
// (finite, under 1e6) and meta.fps is a number in (0, 1000], so consumers (mojo export, the
// Studio, tests) never read past an array or take garbage; errors name the file, the array or
// field, and the element.
#pragma once

#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/export/gltf_writer.h"
#include "engine/io/error.h"

namespace mojo::engine {

class NpzFile;

struct PredictionBodies {
  std::string meta_json;        // the meta member as read
  std::string body_model_hash;  // "" when the file records none
  double fps = 15;
  int samples = 0, frames = 0, history_frames = 0, joints = 0;  // K, F, P, J
  std::vector<double> betas;                                    // [S]
  // Poses in the body model frame: history [P] and samples [K][F].
  std::vector<BodyPose> history;
  std::vector<std::vector<BodyPose>> futures;
  // As glTF motion (history + futures, samples named sample_1 ...).
  GltfMotion motion() const;
};

// `name` names the file in messages. `max_shapes` (> 0): more betas are refused.
Expected<PredictionBodies> predictionBodiesFromNpz(const NpzFile& npz, const std::string& name,
                                                   int max_shapes = 0);
Expected<PredictionBodies> readPredictionBodies(const std::string& path, int max_shapes = 0);

}  // namespace mojo::engine
