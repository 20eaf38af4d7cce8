#include "app/studio/export_request.h"

#include <cctype>
#include <filesystem>

#include "app/studio/render_job.h"
#include "app/studio/studio_export.h"

namespace mojo::app {
namespace fs = std::filesystem;

const char* exportFormatLabel(ExportFormat f) {
  switch (f) {
    case ExportFormat::kGltf:
      return "glTF 2.0 (.glb)";
    case ExportFormat::kBvh:
      return "BVH of one sample (.bvh)";
    case ExportFormat::kVideo:
      return "video (.mp4)";
    case ExportFormat::kFilmstrip:
      return "filmstrip (.png)";
  }
  return "";
}

const char* exportExtension(ExportFormat f) {
  switch (f) {
    case ExportFormat::kGltf:
      return ".glb";
    case ExportFormat::kBvh:
      return ".bvh";
    case ExportFormat::kVideo:
      return ".mp4";
    case ExportFormat::kFilmstrip:
      return ".png";
  }
  return "";
}

engine::Expected<ExportFormat> exportFormatForPath(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".glb" || ext == ".gltf") return ExportFormat::kGltf;
  if (ext == ".bvh") return ExportFormat::kBvh;
  if (ext == ".mp4" || ext == ".mkv" || ext == ".webm") return ExportFormat::kVideo;
  if (ext == ".png") return ExportFormat::kFilmstrip;
  return engine::Error("export: " + path +
                       ": expected a name ending in .glb or .gltf (glTF), .bvh, .mp4 (video) or "
                       ".png (filmstrip)");
}

engine::Status ExportRequest::validate(int samples) const {
  if (path.empty()) return engine::Error("export: no file name");
  MOJO_ASSIGN_OR_RETURN(auto by_name, exportFormatForPath(path));
  if (by_name != format)
    return engine::Error("export: " + path + " does not end in " + exportExtension(format) +
                         " (the format chosen: " + exportFormatLabel(format) + ")");
  if (format == ExportFormat::kBvh && (sample < 1 || sample > samples))
    return engine::Error("export: sample " + std::to_string(sample) + ": expected 1 to " +
                         std::to_string(samples));
  return engine::Status();
}

std::string uniqueExportPath(const std::string& folder, const StudioSettings& s,
                             const ExportRequest& r) {
  std::string clip = s.clip.empty() ? "mojo" : fs::path(s.clip).stem().string();
  for (char& c : clip)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) c = '_';
  std::string what =
      r.format == ExportFormat::kGltf
          ? (r.layout == engine::GltfLayout::kSideBySide ? "side_by_side" : "futures")
      : r.format == ExportFormat::kBvh   ? "sample" + std::to_string(r.sample)
      : r.format == ExportFormat::kVideo ? "video"
                                         : "filmstrip";
  const std::string stem = clip + "_f" + std::to_string(s.start_frame) + "_" + what;
  const fs::path dir = folder.empty() ? fs::path(".") : fs::path(folder);
  std::string name = stem + exportExtension(r.format);
  for (int i = 2; fs::exists(dir / name) && i < 100000; ++i)
    name = stem + "_" + std::to_string(i) + exportExtension(r.format);
  return folder.empty() ? name : (dir / name).string();
}

engine::Expected<std::string> writeExport(const ExportRequest& r, const StudioModel& m,
                                          const model::PredictionResult& prediction,
                                          const StudioSettings& s) {
  MOJO_RETURN_IF_ERROR(r.validate(prediction.samples));
  if (fs::exists(r.path))
    return engine::Error("export: " + r.path + " exists; not overwritten (choose another name)");
  switch (r.format) {
    case ExportFormat::kGltf:
      MOJO_RETURN_IF_ERROR(exportPredictionGltf(r.path, m, prediction, s, r.layout, r.face_z));
      return "wrote " + r.path + " (" +
             (r.layout == engine::GltfLayout::kSideBySide ? "side by side"
                                                          : "an animation per sample") +
             (r.face_z ? ", facing +Z" : "") + ")";
    case ExportFormat::kBvh:
      MOJO_RETURN_IF_ERROR(exportPredictionBvh(r.path, m, prediction, r.sample, r.face_z));
      return "wrote " + r.path + " (sample " + std::to_string(r.sample) +
             (r.face_z ? ", facing +Z" : "") + ")";
    case ExportFormat::kVideo:
    case ExportFormat::kFilmstrip: {
      RenderJob job;
      job.settings = s;
      job.settings.playing = false;
      job.output =
          r.format == ExportFormat::kVideo ? RenderOutput::kVideo : RenderOutput::kFilmstrip;
      job.out = r.path;
      MOJO_ASSIGN_OR_RETURN(auto report, runRenderJob(job));
      return "wrote " + r.path + " (" + report.summary + ")";
    }
  }
  return engine::Error("export: unknown format");
}

}  // namespace mojo::app
