#include "engine/motion/resample.h"

#include <cmath>

namespace mojo::engine {

Status ResampleOptions::validate() const {
  if (!(target_fps > 0) || !std::isfinite(target_fps) || target_fps > 10000) {
    return Error("option target_fps must be in (0, 10000], got " + std::to_string(target_fps));
  }
  return Status::Ok();
}

Expected<Clip> resampleClip(const Clip& clip, const ResampleOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  if (!(clip.fps > 0)) return Error("resample: the clip has no frame rate");
  const int in_frames = clip.numFrames();
  if (in_frames == 0) return Error("resample: the clip has no frames");
  Clip out;
  out.skeleton = clip.skeleton;
  out.up = clip.up;
  out.source = clip.source;
  out.fps = options.target_fps;
  // A small epsilon keeps the last frame when duration * fps is an integer up to rounding.
  const int out_frames =
      static_cast<int>(std::floor(clip.duration() * options.target_fps + 1e-9)) + 1;
  out.resize(out_frames);
  const int nj = clip.numJoints();
  for (int k = 0; k < out_frames; ++k) {
    double u = k * clip.fps / options.target_fps;  // position in input frames
    int i0 = std::min(static_cast<int>(std::floor(u + 1e-9)), in_frames - 1);
    int i1 = std::min(i0 + 1, in_frames - 1);
    double w = std::clamp(u - i0, 0.0, 1.0);
    if (w < 1e-9) w = 0.0;
    for (int j = 0; j < nj; ++j) {
      if (w == 0.0) {
        out.rotation(k, j) = clip.rotation(i0, j);
        out.translation(k, j) = clip.translation(i0, j);
      } else {
        out.rotation(k, j) = clip.rotation(i0, j).slerp(w, clip.rotation(i1, j)).normalized();
        out.translation(k, j) = (1.0 - w) * clip.translation(i0, j) + w * clip.translation(i1, j);
      }
    }
  }
  return out;
}

}  // namespace mojo::engine
