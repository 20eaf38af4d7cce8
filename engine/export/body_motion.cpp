#include "engine/export/body_motion.h"

#include "engine/export/body_clip.h"

namespace mojo::engine {

Expected<Clip> sampleClip(const BodyModel& model, const GltfMotion& motion, std::size_t sample,
                          double fps) {
  if (sample >= motion.samples.size())
    return Error("sample " + std::to_string(sample + 1) + ": the motion has " +
                 std::to_string(motion.samples.size()));
  std::vector<BodyPose> frames = motion.history;
  frames.insert(frames.end(), motion.samples[sample].begin(), motion.samples[sample].end());
  return bodyPosesToClip(model, motion.betas, frames, fps);
}

Expected<GltfLayout> parseGltfLayout(const std::string& name) {
  if (name == "animations") return GltfLayout::kAnimationPerSample;
  if (name == "side-by-side") return GltfLayout::kSideBySide;
  return Error("layout: expected animations or side-by-side, got \"" + name + "\"");
}

}  // namespace mojo::engine
