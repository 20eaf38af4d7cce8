// The Studio's exports: the prediction as glTF (Ctrl+E, `mojo export`), the window with an edited
// history as BVH (Ctrl+S), and the prediction result -> engine motion conversion they share.
#pragma once

#include <string>

#include "app/studio/clip_document.h"
#include "app/studio/history_edit.h"
#include "app/studio/studio_model.h"
#include "app/studio/studio_settings.h"
#include "engine/export/gltf_writer.h"

namespace mojo::app {

// Bodies of a prediction (history fits and futures) as glTF motion; samples with solo respected
// when `solo` >= 1.
engine::GltfMotion predictionMotion(const model::PredictionResult& r, int solo = 0);

// The settings recorded in the file's extras: model, K, L, seed, projection, fps, source.
std::string predictionExtras(const StudioModel& m, const model::PredictionResult& r,
                             const std::string& source);

// The armature is named after the body file; face_z: turned so the last observed body faces +Z
// above the origin (engine/export/face_forward.h).
engine::Status exportPredictionGltf(const std::string& path, const StudioModel& m,
                                    const model::PredictionResult& r, const StudioSettings& s,
                                    engine::GltfLayout layout, bool face_z = false);

// One sample (1-based) of the prediction, history then future, as BVH of the body's skeleton.
engine::Status exportPredictionBvh(const std::string& path, const StudioModel& m,
                                   const model::PredictionResult& r, int sample,
                                   bool face_z = false);

// A take (engine/export/take_file.h): glTF with the animations "history" (the clip's frames) and
// "take" (the whole take), or the whole take as BVH, by `bvh`.
engine::Status exportTake(const std::string& path, const StudioModel& m, const engine::Take& take,
                          bool bvh, bool face_z = false);

// The window's body (history with the edits, then the recorded future) as a BVH of the body's
// skeleton at the dataset fps.
engine::Status saveWindowBvh(const std::string& path, const StudioModel& m, const ClipDocument& d,
                             int window, const HistoryEdits& edits);

}  // namespace mojo::app
