// What the Studio's Export dialog (Ctrl+E) and `mojo-studio --export FILE` write: the prediction
// as glTF (one animation per sample, or side by side), one sample as BVH, a video or a
// filmstrip of the current state. Default names are unique in their folder
// ("<clip>_f<frame>_<what>.<ext>", then "_2", "_3", ...), so a second export never fails with
// "exists"; an existing file is never replaced.
#pragma once

#include <string>

#include "app/studio/studio_model.h"
#include "app/studio/studio_settings.h"
#include "engine/export/gltf_writer.h"
#include "engine/io/error.h"

namespace mojo::app {

enum class ExportFormat { kGltf, kBvh, kVideo, kFilmstrip };
const char* exportFormatLabel(ExportFormat f);  // "glTF 2.0 (.glb)", ...
const char* exportExtension(ExportFormat f);    // ".glb", ".bvh", ".mp4", ".png"
// By the file name: .glb/.gltf, .bvh, .mp4/.mkv/.webm, .png; an error names the name otherwise.
engine::Expected<ExportFormat> exportFormatForPath(const std::string& path);

struct ExportRequest {
  ExportFormat format = ExportFormat::kGltf;
  engine::GltfLayout layout = engine::GltfLayout::kAnimationPerSample;  // glTF
  int sample = 1;       // BVH: which sample, 1-based
  bool face_z = false;  // glTF and BVH: the last observed body faces +Z above the origin
  std::string path;
  // `samples`: the prediction's K.
  engine::Status validate(int samples) const;
};

// A file name for the request in `folder` that does not exist yet.
std::string uniqueExportPath(const std::string& folder, const StudioSettings& s,
                             const ExportRequest& r);

// Writes glTF or BVH from the shown prediction (milliseconds), or renders a video or filmstrip
// of the settings' state (predicts again with the same seed: the same futures; seconds). Never
// replaces an existing file. Returns a one-line summary of what was written.
engine::Expected<std::string> writeExport(const ExportRequest& r, const StudioModel& m,
                                          const model::PredictionResult& prediction,
                                          const StudioSettings& s);

}  // namespace mojo::app
