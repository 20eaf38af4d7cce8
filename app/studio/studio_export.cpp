#include "app/studio/studio_export.h"

#include <nlohmann/json.hpp>

#include "engine/export/body_clip.h"
#include "engine/export/body_motion.h"
#include "engine/export/face_forward.h"
#include "engine/motion/bvh_writer.h"
#include "engine/util/assets.h"

namespace mojo::app {

engine::GltfMotion predictionMotion(const model::PredictionResult& r, int solo) {
  const engine::PredictionPoseArrays<float> a{r.history_poses,
                                              r.history_translations,
                                              r.poses,
                                              r.translations,
                                              r.hasBodies() ? r.samples : 0,
                                              r.frames,
                                              r.frames_ready,
                                              r.body_joints};
  return engine::predictionMotion(a, r.betas, solo);
}

std::string predictionExtras(const StudioModel& m, const model::PredictionResult& r,
                             const std::string& source) {
  const auto& o = r.options;
  const int bands = !o.dlow ? 0 : o.bands < 0 ? m.info().dlow_bands : o.bands;
  nlohmann::json j = {{"mojo",
                       {{"model", m.model_path},
                        {"body_model", m.body_path},
                        {"body_model_hash", m.body_hash},
                        {"layout", m.info().layout},
                        {"samples", r.samples},
                        {"bands", bands},
                        {"dlow", o.dlow},
                        {"seed", o.seed},
                        {"projection", o.projection},
                        {"contacts", o.projection && o.contacts},
                        {"normalize_size", o.normalize_size && m.info().size_reference > 0},
                        {"fps", m.info().fps},
                        {"history_frames", m.info().past_frames},
                        {"future_frames", r.frames},
                        {"source", source}}}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

engine::Status exportPredictionGltf(const std::string& path, const StudioModel& m,
                                    const model::PredictionResult& r, const StudioSettings& s,
                                    engine::GltfLayout layout, bool face_z) {
  if (!r.hasBodies())
    return engine::Error("the prediction has no fitted bodies (predict with bodies first)");
  if (r.frames_ready < r.frames) return engine::Error("the prediction is still running");
  engine::GltfExportOptions o;
  o.layout = layout;
  o.fps = m.info().fps;
  o.spacing = s.spacing;
  o.extras_json = predictionExtras(m, r, s.clip);
  o.name = engine::gltfName(engine::bodyStem(m.body_path));
  engine::GltfMotion motion = predictionMotion(r, s.solo);
  if (face_z) MOJO_RETURN_IF_ERROR(engine::faceForward(m.body, &motion));
  return engine::writeGltf(path, m.body, motion, o);
}

engine::Status exportPredictionBvh(const std::string& path, const StudioModel& m,
                                   const model::PredictionResult& r, int sample, bool face_z) {
  if (!r.hasBodies())
    return engine::Error("the prediction has no fitted bodies (predict with bodies first)");
  if (r.frames_ready < r.frames) return engine::Error("the prediction is still running");
  if (sample < 1 || sample > r.samples)
    return engine::Error("sample " + std::to_string(sample) + ": expected 1 to " +
                         std::to_string(r.samples));
  engine::GltfMotion motion = predictionMotion(r, sample);
  if (face_z) MOJO_RETURN_IF_ERROR(engine::faceForward(m.body, &motion));
  MOJO_ASSIGN_OR_RETURN(auto clip, engine::sampleClip(m.body, motion, 0, m.info().fps));
  clip.source.path = path;
  return engine::writeBvh(clip, path);
}

engine::Status exportTake(const std::string& path, const StudioModel& m, const engine::Take& take,
                          bool bvh, bool face_z) {
  engine::GltfMotion motion = engine::takeMotion(take);
  if (face_z) MOJO_RETURN_IF_ERROR(engine::faceForward(m.body, &motion));
  if (bvh) {
    std::vector<engine::BodyPose> frames = motion.history;
    for (const auto& s : motion.samples) frames.insert(frames.end(), s.begin(), s.end());
    MOJO_ASSIGN_OR_RETURN(auto clip,
                          engine::bodyPosesToClip(m.body, motion.betas, frames, take.fps));
    clip.source.path = path;
    return engine::writeBvh(clip, path);
  }
  engine::GltfExportOptions o;
  o.layout = engine::GltfLayout::kAnimationPerSample;
  o.fps = take.fps;
  nlohmann::json extras = nlohmann::json::parse(take.meta_json, nullptr, false);
  if (!extras.is_object()) extras = nlohmann::json::object();
  o.extras_json = nlohmann::json({{"mojo", extras}})
                      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  o.name = engine::gltfName(engine::bodyStem(m.body_path));
  return engine::writeGltf(path, m.body, motion, o);
}

engine::Status saveWindowBvh(const std::string& path, const StudioModel& m, const ClipDocument& d,
                             int window, const HistoryEdits& edits) {
  std::vector<engine::BodyPose> poses;
  for (int f = 0; f < d.windowFrames(); ++f) {
    auto p = d.bodyAt(window, f);
    poses.push_back(f < d.pastFrames() ? applyEdits(edits, p) : p);
  }
  MOJO_ASSIGN_OR_RETURN(auto clip,
                        engine::bodyPosesToClip(m.body, poses[0].betas, poses, d.data.fps));
  clip.source.path = path;
  return engine::writeBvh(clip, path);
}

}  // namespace mojo::app
