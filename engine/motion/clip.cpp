#include "engine/motion/clip.h"

#include <cmath>

namespace mojo::engine {

int Clip::numFrames() const {
  int j = skeleton.numJoints();
  return j == 0 ? 0 : static_cast<int>(rotations.size() / j);
}

double Clip::duration() const {
  int f = numFrames();
  return (f <= 1 || fps <= 0) ? 0.0 : (f - 1) / fps;
}

void Clip::resize(int frames) {
  int j = skeleton.numJoints();
  rotations.assign(static_cast<std::size_t>(frames) * j, Eigen::Quaterniond::Identity());
  translations.resize(static_cast<std::size_t>(frames) * j);
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < j; ++k) translation(f, k) = skeleton.joint(k).offset;
  }
}

void Clip::keepFrames(int first, int count) {
  int j = skeleton.numJoints();
  MOJO_CHECK(first >= 0 && count >= 0 && first + count <= numFrames());
  rotations.erase(rotations.begin(), rotations.begin() + static_cast<std::ptrdiff_t>(first) * j);
  rotations.resize(static_cast<std::size_t>(count) * j);
  translations.erase(translations.begin(),
                     translations.begin() + static_cast<std::ptrdiff_t>(first) * j);
  translations.resize(static_cast<std::size_t>(count) * j);
  source.first_source_frame += first;
}

Status Clip::validate() const {
  MOJO_RETURN_IF_ERROR(skeleton.validate());
  if (!(fps > 0) || !std::isfinite(fps)) return Error("frame rate must be positive");
  std::size_t j = skeleton.numJoints();
  if (rotations.size() % j != 0 || translations.size() != rotations.size()) {
    return Error("rotation/translation arrays do not match the joint count");
  }
  for (int f = 0; f < numFrames(); ++f) {
    for (int k = 0; k < numJoints(); ++k) {
      const auto& q = rotation(f, k);
      if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6) {
        return Error("frame " + std::to_string(f) + " joint '" + skeleton.joint(k).name +
                     "': rotation is not a finite unit quaternion");
      }
      if (!translation(f, k).allFinite()) {
        return Error("frame " + std::to_string(f) + " joint '" + skeleton.joint(k).name +
                     "': translation is not finite");
      }
    }
  }
  return Status::Ok();
}

}  // namespace mojo::engine
