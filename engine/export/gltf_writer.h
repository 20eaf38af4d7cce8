// glTF 2.0 binary (.glb) export of predicted bodies: one skinned mesh of the fitted shape with the
// body model's skeleton, animated by per-frame poses (frames at k / fps seconds). Layouts: one
// body with an animation per sample (each = the history followed by that future) plus one of the
// history alone; or all samples side by side (one skeleton and mesh instance per sample, one
// animation). glTF frame: metres, Y up, +Z forward (the body model frame). Written atomically.
// glTF stores times in seconds and has no frame rate: the fps is recorded as "fps" in the
// asset's, the scene's and every animation's extras (three.js: gltf.asset.extras.fps and
// scene.userData.fps; Blender: the scene's custom property), with "frames" per animation.
#pragma once

#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/io/error.h"

namespace mojo::engine {

enum class GltfLayout { kAnimationPerSample, kSideBySide };

struct GltfExportOptions {
  GltfLayout layout = GltfLayout::kAnimationPerSample;
  double fps = 15;       // frames per second of the poses
  double spacing = 1.0;  // metres between samples side by side (along +X)
  // The armature's name (the glTF skin; Blender names the armature object and its actions
  // "<animation>_<name>" after it) and, with "_mesh", the mesh node's. Letters, digits, '_',
  // '-' and '.', 1 to 64 characters; the export command passes the body's file stem.
  std::string name = "body";
  std::string generator = "MOJO Studio";
  // A JSON object stored as the asset's extras (settings); absolute paths in its strings are
  // cut to the file name (a shared file does not name the user's folders).
  std::string extras_json;
  // GLB (binary container) or .gltf JSON with the buffer embedded as a data URI. writeGltf
  // chooses by the file name (.gltf: JSON), makeGltf follows this.
  bool binary = true;
  Status validate() const;
};

struct GltfMotion {
  std::vector<double> betas;                   // the shape (bone lengths and mesh)
  std::vector<BodyPose> history;               // [P] observed frames
  std::vector<std::vector<BodyPose>> samples;  // [K][F] futures
  std::vector<std::string> sample_names;       // [K] optional ("sample_1" ...)
};

// `text` as a valid GltfExportOptions::name: other characters become '_', cut to 64, "body" when
// empty (for names from file stems).
std::string gltfName(const std::string& text);

// The glTF document as bytes (GLB, or JSON text when !options.binary).
Expected<std::string> makeGltf(const BodyModel& model, const GltfMotion& motion,
                               const GltfExportOptions& options);
Status writeGltf(const std::string& path, const BodyModel& model, const GltfMotion& motion,
                 const GltfExportOptions& options);

}  // namespace mojo::engine
