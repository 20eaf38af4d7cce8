// A prediction's fitted bodies as motion to export, from the arrays that hold them (a prediction
// file's, engine/export/prediction_file.h, or a PredictionResult's in memory): the one
// conversion behind every glTF and BVH export of predictions (`mojo export`, the Studio).
// Body model frame (Y up), metres, radians.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/export/gltf_writer.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

// Frames first .. first + count of flat axis-angles aa [*, J3] and translations t [*, 3], each
// with `betas`. T: float (PredictionResult) or double (a file's arrays).
template <typename T>
std::vector<BodyPose> posesFromArrays(const std::vector<T>& aa, const std::vector<T>& t,
                                      std::size_t first, std::size_t count, std::size_t J3,
                                      const std::vector<double>& betas) {
  std::vector<BodyPose> out;
  for (std::size_t f = first; f < first + count; ++f) {
    BodyPose b;
    b.betas = betas;
    b.axis_angles.assign(aa.begin() + f * J3, aa.begin() + (f + 1) * J3);
    b.translation = {double(t[3 * f]), double(t[3 * f + 1]), double(t[3 * f + 2])};
    out.push_back(b);
  }
  return out;
}

// The arrays of a prediction with fitted bodies: history [P, 3 J] and [P, 3], futures [K, F, 3 J]
// and [K, F, 3]; `frames_ready` <= F frames of each future are taken (a running prediction).
template <typename T>
struct PredictionPoseArrays {
  const std::vector<T>& history_poses;
  const std::vector<T>& history_translations;
  const std::vector<T>& poses;
  const std::vector<T>& translations;
  int samples = 0, frames = 0, frames_ready = 0, joints = 0;  // K, F, ready, J
};

// History and futures as glTF motion, samples named sample_1 ...; solo > 0: only that sample
// (1-based).
template <typename T>
GltfMotion predictionMotion(const PredictionPoseArrays<T>& a, const std::vector<double>& betas,
                            int solo = 0) {
  GltfMotion m;
  m.betas = betas;
  const std::size_t J3 = 3 * static_cast<std::size_t>(a.joints);
  const std::size_t P = J3 > 0 ? a.history_poses.size() / J3 : 0;
  m.history = posesFromArrays(a.history_poses, a.history_translations, 0, P, J3, betas);
  for (int k = 0; k < a.samples; ++k) {
    if (solo > 0 && solo != k + 1) continue;
    m.samples.push_back(posesFromArrays(a.poses, a.translations,
                                        static_cast<std::size_t>(k) * a.frames,
                                        static_cast<std::size_t>(a.frames_ready), J3, betas));
    m.sample_names.push_back("sample_" + std::to_string(k + 1));
  }
  return m;
}

// Sample `sample` (0-based index into motion.samples) after the history, as one clip of the
// body's skeleton (engine/export/body_clip.h) at `fps`.
Expected<Clip> sampleClip(const BodyModel& model, const GltfMotion& motion, std::size_t sample,
                          double fps);

// "animations" (one animation per sample) or "side-by-side" (every sample in one).
Expected<GltfLayout> parseGltfLayout(const std::string& name);

}  // namespace mojo::engine
