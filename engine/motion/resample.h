// Resampling a clip to any frame rate by its true rate: frame k of the result is the pose at
// time k / target_fps, slerp for rotations and linear interpolation for translations.
#pragma once

#include "engine/io/error.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

struct ResampleOptions {
  double target_fps = 15.0;  // frames per second of the result
  Status validate() const;
};

// The result covers [0, duration]: floor(duration * target_fps) + 1 frames.
Expected<Clip> resampleClip(const Clip& clip, const ResampleOptions& options);

}  // namespace mojo::engine
