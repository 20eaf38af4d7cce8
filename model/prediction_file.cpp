#include "model/prediction_file.h"

#include <nlohmann/json.hpp>

#include "engine/body/smpl_skeleton.h"

namespace mojo::model {

engine::NpzFile predictionNpz(const PredictionResult& r, const ModelInfo& info,
                              const engine::MarkerLayout& layout, const PredictionSource& s) {
  const PredictOptions& o = r.options;
  const std::int64_t K = r.samples, P = info.past_frames, F = info.future_frames, M = layout.size();
  const std::int64_t R = M > 0 ? static_cast<std::int64_t>(s.truth.size()) / (3 * M) : 0;
  nlohmann::json meta = {{"format", "mojo-prediction"},
                         {"version", 1},
                         {"model", s.model_path},
                         {"body_model", s.body_path},
                         {"body_model_hash", s.body_hash},
                         {"layout", s.layout_name},
                         {"source", s.description},
                         {"samples", K},
                         {"bands", !o.dlow       ? 0
                                   : o.bands < 0 ? info.dlow_bands
                                                 : o.bands},
                         {"dlow", o.dlow},
                         {"projection", o.projection},
                         {"normalize_size", o.normalize_size && info.size_reference > 0},
                         {"size_scale", r.size_scale},
                         {"seed", o.seed},
                         {"fps", info.fps},
                         {"seconds",
                          {{"total", s.seconds_total},
                           {"shape", r.seconds_shape},
                           {"network", r.seconds_network},
                           {"fitting", r.seconds_fitting}}},
                         {"sample_errors", r.sample_errors},
                         {"recorded_future_frames", R}};
  engine::NpzFile npz;
  npz.set("meta", engine::makeNpyString(
                      meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
  npz.set("markers", engine::makeNpyArray(r.marker_positions, {K, F, M, 3}));
  npz.set("history", engine::makeNpyArray(s.history, {P, M, 3}));
  npz.set("ground_truth", engine::makeNpyArray(s.truth, {R, M, 3}));
  npz.set("marker_names", engine::makeNpyStrings(layout.names));
  npz.set("canonical_rotation", engine::makeNpyArray(s.canonical_rotation, {3, 3}));
  npz.set("canonical_origin", engine::makeNpyArray(s.canonical_origin, {3}));
  if (o.projection) {
    npz.set("raw_markers", engine::makeNpyArray(r.raw_markers, {K, F, M, 3}));
    npz.set("joints", engine::makeNpyArray(r.joint_positions, {K, F, engine::kBodyJoints, 3}));
    npz.set("poses", engine::makeNpyArray(r.poses, {K, F, 3L * r.body_joints}));
    npz.set("trans", engine::makeNpyArray(r.translations, {K, F, 3}));
    npz.set("betas", engine::makeNpyArray(r.betas, {static_cast<std::int64_t>(r.betas.size())}));
    npz.set("residuals", engine::makeNpyArray(r.residuals, {K, F}));
    npz.set("history_poses", engine::makeNpyArray(r.history_poses, {P, 3L * r.body_joints}));
    npz.set("history_trans", engine::makeNpyArray(r.history_translations, {P, 3}));
  }
  return npz;
}

}  // namespace mojo::model
