#include "app/studio/studio_model.h"

#include <cstdlib>

#include "engine/body/body_model_file.h"
#include "engine/io/file_io.h"
#include "engine/motion/motion_dataset.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {

std::string assetsDir() {
  const char* env = std::getenv("MOJO_ASSETS");
  return env && *env ? env : MOJO_ASSETS_DIR;
}

model::PredictOptions StudioModel::predictOptions() const {
  model::PredictOptions o;
  if (has_prior) {
    o.fit.pose_prior = &prior;
    o.fit.learned_prior_weight = 1e-3;
    o.fit.joint_limit_weight = 0.1;
  }
  return o;
}

engine::Expected<std::shared_ptr<const StudioModel>> StudioModel::load(
    const StudioModelPaths& paths) {
  auto m = std::make_shared<StudioModel>();
  m->model_path = paths.model.empty() ? assetsDir() + "/models/dlow_cmu41.pt" : paths.model;
  m->body_path = paths.body.empty() ? assetsDir() + "/body/mojo_body.npz" : paths.body;
  m->prior_path =
      paths.prior.empty() ? assetsDir() + "/prior/mojo_body_pose_prior.json" : paths.prior;
  MOJO_ASSIGN_OR_RETURN(auto bytes, engine::readFile(m->body_path));
  m->body_hash = engine::fnv1a64Hex(bytes);
  MOJO_ASSIGN_OR_RETURN(m->body, engine::loadBodyModel(m->body_path));
  MOJO_ASSIGN_OR_RETURN(auto layout_name, model::modelLayoutName(m->model_path));
  const std::string layout_path = assetsDir() + "/markers/mojo_body_" + layout_name + ".json";
  MOJO_ASSIGN_OR_RETURN(m->layout, engine::loadMarkerLayout(layout_path));
  if (m->prior_path != "none") {
    MOJO_ASSIGN_OR_RETURN(m->prior, engine::loadPosePrior(m->prior_path));
    if (!m->prior.body_model.empty() && m->prior.body_model != m->body_hash)
      return engine::Error(m->prior_path + ": learned for another body model (" +
                           m->prior.body_model + ", this one is " + m->body_hash + ")");
    m->has_prior = true;
  }
  MOJO_ASSIGN_OR_RETURN(m->predictor,
                        model::Predictor::load(m->model_path, m->body, m->body_hash, m->layout));
  return std::shared_ptr<const StudioModel>(std::move(m));
}

}  // namespace mojo::app
