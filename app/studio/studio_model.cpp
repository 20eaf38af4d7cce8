#include "app/studio/studio_model.h"

#include "engine/body/skinned_mesh.h"
#include "engine/util/assets.h"

#ifndef MOJO_ASSETS_DIR
#define MOJO_ASSETS_DIR "assets"
#endif

namespace mojo::app {

std::string assetsDir() { return engine::assetsDir(); }

engine::Expected<std::shared_ptr<const StudioModel>> StudioModel::load(
    const StudioModelPaths& paths) {
  auto m = std::make_shared<StudioModel>();
  MOJO_RETURN_IF_ERROR(model::PredictionKit::load(paths, m.get()));
  MOJO_ASSIGN_OR_RETURN(m->display_lod,
                        engine::planMeshLod(engine::makeSkinnedMesh(
                            m->body, std::vector<double>(m->body.numShapes(), 0.0))));
  return std::shared_ptr<const StudioModel>(std::move(m));
}

}  // namespace mojo::app
