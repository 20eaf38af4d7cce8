#include "engine/motion/locomotion_loop.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

namespace mojo::engine {
namespace {

Eigen::Vector3d point(const float* joints, int num_joints, int frame, int joint) {
  const float* p = joints + (static_cast<std::size_t>(frame) * num_joints + joint) * 3;
  return {p[0], p[1], p[2]};
}

// The turn about +z and the horizontal shift that best carry the joints of frames a - 1 .. a + 1
// onto those of b - 1 .. b + 1 (2D Procrustes on the horizontal coordinates; heights are kept),
// with the RMS 3D distance left.
LocomotionLoop alignCycle(const float* joints, int num_joints, int a, int b) {
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  const int n = 3 * num_joints;
  for (int d = -1; d <= 1; ++d) {
    for (int j = 0; j < num_joints; ++j) {
      ca += point(joints, num_joints, a + d, j).head<2>();
      cb += point(joints, num_joints, b + d, j).head<2>();
    }
  }
  ca /= n, cb /= n;
  double sin_sum = 0, cos_sum = 0;
  for (int d = -1; d <= 1; ++d) {
    for (int j = 0; j < num_joints; ++j) {
      const Eigen::Vector2d u = point(joints, num_joints, a + d, j).head<2>() - ca;
      const Eigen::Vector2d v = point(joints, num_joints, b + d, j).head<2>() - cb;
      sin_sum += u.x() * v.y() - u.y() * v.x();
      cos_sum += u.x() * v.x() + u.y() * v.y();
    }
  }
  LocomotionLoop loop;
  loop.from = a, loop.to = b;
  loop.yaw = std::atan2(sin_sum, cos_sum);
  const Eigen::Rotation2Dd turn(loop.yaw);
  loop.shift = cb - turn * ca;
  double squared = 0;
  for (int d = -1; d <= 1; ++d) {
    for (int j = 0; j < num_joints; ++j) {
      const Eigen::Vector3d moved = loop.apply(point(joints, num_joints, a + d, j));
      squared += (moved - point(joints, num_joints, b + d, j)).squaredNorm();
    }
  }
  loop.mismatch = std::sqrt(squared / n);
  return loop;
}

}  // namespace

Status LocomotionLoopOptions::validate() const {
  if (!(min_speed >= 0 && min_speed <= 20))
    return Error("locomotion loop: min_speed must be 0 to 20 m/s, not " +
                 std::to_string(min_speed));
  if (!(min_period > 0 && min_period <= max_period && max_period <= 10))
    return Error("locomotion loop: periods must satisfy 0 < min_period <= max_period <= 10 s");
  if (!(max_trim >= 0 && max_trim <= 10))
    return Error("locomotion loop: max_trim must be 0 to 10 s");
  if (!(max_mismatch > 0 && max_mismatch <= 1))
    return Error("locomotion loop: max_mismatch must be in (0, 1] m");
  return Status::Ok();
}

Eigen::Vector3d LocomotionLoop::apply(const Eigen::Vector3d& p, int repeat) const {
  const Eigen::Rotation2Dd turn(yaw);
  Eigen::Vector3d q = p;
  for (int r = 0; r < repeat; ++r) q.head<2>() = turn * q.head<2>() + shift;
  return q;
}

std::optional<LocomotionLoop> findLocomotionLoop(const float* joints, int frames, int num_joints,
                                                 double fps, const LocomotionLoopOptions& options,
                                                 const std::int32_t* glitch) {
  if (!(fps > 0 && fps <= 1000) || num_joints < 3 || frames < 4 || !options.validate().ok())
    return std::nullopt;
  const int shortest = std::max(2, static_cast<int>(std::ceil(options.min_period * fps - 1e-9)));
  const int longest = static_cast<int>(std::floor(options.max_period * fps + 1e-9));
  const int trim = static_cast<int>(std::floor(options.max_trim * fps + 1e-9));
  // Prefix counts over frames 0 .. f - 1: glitch frames, and frames holding a coordinate that
  // is not finite (a cycle copies every frame it spans).
  std::vector<int> glitch_before(frames + 1, 0), nonfinite_before(frames + 1, 0);
  const std::size_t frame_values = static_cast<std::size_t>(num_joints) * 3;
  for (int f = 0; f < frames; ++f) {
    bool nonfinite = false;
    for (std::size_t k = 0; k < frame_values && !nonfinite; ++k)
      nonfinite = !std::isfinite(joints[f * frame_values + k]);
    glitch_before[f + 1] = glitch_before[f] + (glitch != nullptr && glitch[f] != 0);
    nonfinite_before[f + 1] = nonfinite_before[f] + nonfinite;
  }
  std::optional<LocomotionLoop> best;
  // The cycle's last frame `to`: frame to + 1 is recorded (for the alignment), and at most
  // trim + 1 recorded frames follow it (those a loop replaces).
  for (int to = frames - 2; to >= std::max(2, frames - 2 - trim); --to) {
    for (int period = shortest; period <= longest; ++period) {
      const int from = to - period;
      if (from < 1) break;
      // No glitch on frames from .. to + 1 (a glitch frame jumps from its predecessor), and every
      // coordinate of frames from - 1 .. to + 1 finite.
      if (glitch_before[to + 2] - glitch_before[from] != 0) continue;
      if (nonfinite_before[to + 2] - nonfinite_before[from - 1] != 0) continue;
      const Eigen::Vector2d travel =
          point(joints, num_joints, to, 0).head<2>() - point(joints, num_joints, from, 0).head<2>();
      // Negated comparisons: a NaN speed or mismatch is refused.
      if (!(travel.norm() * fps / period >= options.min_speed)) continue;
      LocomotionLoop loop = alignCycle(joints, num_joints, from, to);
      if (!(loop.mismatch <= options.max_mismatch)) continue;
      if (!best || loop.mismatch < best->mismatch) best = loop;
    }
  }
  return best;
}

void extendByLoop(const LocomotionLoop& loop, int points, int extra, std::vector<float>* sequence) {
  const std::size_t frame_values = static_cast<std::size_t>(points) * 3;
  if (loop.period() < 1 || loop.from < 0 || points < 1 || extra < 0 ||
      sequence->size() < (static_cast<std::size_t>(loop.to) + 1) * frame_values)
    return;
  sequence->resize((static_cast<std::size_t>(loop.to) + 1 + extra) * frame_values);
  const Eigen::Rotation2Dd turn(loop.yaw);
  for (int f = loop.to + 1; f <= loop.to + extra; ++f) {
    const float* src =
        sequence->data() + static_cast<std::size_t>(f - loop.period()) * frame_values;
    float* dst = sequence->data() + static_cast<std::size_t>(f) * frame_values;
    for (int p = 0; p < points; ++p) {
      const Eigen::Vector2d xy = turn * Eigen::Vector2d(src[3 * p], src[3 * p + 1]) + loop.shift;
      dst[3 * p] = static_cast<float>(xy.x());
      dst[3 * p + 1] = static_cast<float>(xy.y());
      dst[3 * p + 2] = src[3 * p + 2];
    }
  }
}

}  // namespace mojo::engine
