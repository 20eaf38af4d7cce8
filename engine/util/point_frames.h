// Frames of 3D points from the flat float arrays datasets, predictions and networks use
// ([T * N * 3], frame-major, x y z per point) to the Eigen form the metrics and fits take.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace mojo::engine {

// One frame: N points from v [N * 3], each multiplied by `rotation` (e.g. canonical Z up -> the
// body model's Y up).
inline std::vector<Eigen::Vector3d> pointFrame(
    const float* v, int points, const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  std::vector<Eigen::Vector3d> frame(points);
  for (int n = 0; n < points; ++n) {
    const float* p = v + static_cast<std::size_t>(n) * 3;
    frame[n] = rotation * Eigen::Vector3d(p[0], p[1], p[2]);
  }
  return frame;
}

// T frames of N points from v [T * N * 3]: [T][N].
inline std::vector<std::vector<Eigen::Vector3d>> pointFrames(const float* v, int frames,
                                                             int points) {
  std::vector<std::vector<Eigen::Vector3d>> out(frames);
  for (int t = 0; t < frames; ++t)
    out[t] = pointFrame(v + static_cast<std::size_t>(t) * points * 3, points);
  return out;
}

}  // namespace mojo::engine
