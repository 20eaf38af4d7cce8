#include "model/prediction_kit.h"

#include <fstream>

#include "engine/body/body_model_file.h"
#include "engine/io/file_io.h"
#include "engine/motion/motion_dataset.h"
#include "engine/util/assets.h"
#include "model/checkpoint.h"
#include "model/model_meta.h"

namespace mojo::model {

engine::Expected<ModelInfo> readModelInfo(const std::string& model_path) {
  MOJO_ASSIGN_OR_RETURN(const std::string text, readModelMeta(model_path));
  MOJO_ASSIGN_OR_RETURN(ModelMeta meta, parseModelMeta(text, model_path));
  return meta.info;
}

PredictOptions PredictionKit::predictOptions() const {
  PredictOptions o;
  if (has_prior) {
    o.fit.pose_prior = &prior;
    o.fit.learned_prior_weight = engine::kLearnedPriorWeight;
    o.fit.joint_limit_weight = 0.1;
  }
  return o;
}

engine::Status PredictionKit::load(const PredictionKitPaths& paths, PredictionKit* m) {
  m->model_path = paths.model.empty() ? engine::defaultModelPath() : paths.model;
  // The body the model was trained on (its recorded hash among the shipped bodies) unless the
  // paths name one; then that body's learned prior, if it has one.
  MOJO_ASSIGN_OR_RETURN(const ModelInfo probe, readModelInfo(m->model_path));
  auto body = engine::bodyFor(paths.body, probe.body_model_hash);
  if (!body.ok()) return engine::Error(m->model_path + ": " + body.error().message());
  m->body_path = *body;
  m->prior_path = paths.prior;
  if (m->prior_path.empty()) {
    m->prior_path = engine::posePriorPath(m->body_path);
    if (!std::ifstream(m->prior_path).good()) m->prior_path = "none";
  }
  MOJO_ASSIGN_OR_RETURN(auto bytes, engine::readFile(m->body_path));
  m->body_hash = engine::fnv1a64Hex(bytes);
  MOJO_ASSIGN_OR_RETURN(m->body, engine::loadBodyModel(m->body_path));
  MOJO_ASSIGN_OR_RETURN(auto layout_name, modelLayoutName(m->model_path));
  const std::string layout_path = engine::markerLayoutPath(m->body_path, layout_name);
  MOJO_ASSIGN_OR_RETURN(m->layout, engine::loadMarkerLayout(layout_path));
  if (m->prior_path != "none") {
    MOJO_ASSIGN_OR_RETURN(m->prior, engine::loadPosePrior(m->prior_path));
    if (!m->prior.body_model.empty() && m->prior.body_model != m->body_hash)
      return engine::Error(m->prior_path + ": learned for another body model (" +
                           m->prior.body_model + ", this one is " + m->body_hash + ")");
    m->has_prior = true;
  }
  MOJO_ASSIGN_OR_RETURN(m->predictor,
                        Predictor::load(m->model_path, m->body, m->body_hash, m->layout));
  return engine::Status::Ok();
}

}  // namespace mojo::model
