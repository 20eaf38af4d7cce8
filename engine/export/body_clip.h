// A body model's skeleton animated by fitted poses, as a Clip (for BVH export and the Studio's
// "save edited clip"): joints = the model's joints with rest offsets J(beta)_j - J(beta)_parent;
// the root carries position channels at J_0 + translation, and every leaf joint an End Site
// (joints J.. of the clip, named LEAF_end). Metres, Y up (the body model frame).
#pragma once

#include <vector>

#include "engine/body/body_model.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

// poses: one per frame (axis-angles [J * 3] and translation); betas give the bone lengths.
Expected<Clip> bodyPosesToClip(const BodyModel& model, const std::vector<double>& betas,
                               const std::vector<BodyPose>& poses, double fps);

}  // namespace mojo::engine
