// Looping the gait at the end of a clip: a training-data extension for clips that end while the
// performer still walks or runs (CMU's walks end at the capture volume's edge after 2-4 s, less
// than one 4 s training window). The last gait cycle of the clip is found (two frames one cycle
// apart whose bodies agree once the earlier is turned about the vertical and moved across the
// ground onto the later) and the clip is carried on by repeating that cycle, each repetition
// moved on by the same turn and translation: the walk goes on at the clip's own pace, along its
// own curve. Positions are world frame, Z up, metres; frames at `fps`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct LocomotionLoopOptions {
  double min_speed = 0.5;      // m/s: the pelvis's mean horizontal speed over the last cycle
  double min_period = 0.5;     // s: the shortest gait cycle (two steps) searched
  double max_period = 1.6;     // s: the longest
  double max_trim = 0.5;       // s: the cycle may end this long (and one frame) before the last
  double max_mismatch = 0.03;  // m: RMS joint distance of the aligned frames (three at each end)
  Status validate() const;
};

// A cycle: frame `to` is frame `from` turned by `yaw` (radians, about +z through the world
// origin) and then moved by `shift` (horizontal, metres); the clip carries on after `to` with
// frames from + 1, from + 2, ... moved the same way.
struct LocomotionLoop {
  int from = 0, to = 0;
  double yaw = 0;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  double mismatch = 0;  // m, RMS over the joints of frames from - 1 .. from + 1 against to - 1 ..
  int period() const { return to - from; }
  // The rigid motion applied `repeat` times (repeat >= 0) to a world point.
  Eigen::Vector3d apply(const Eigen::Vector3d& p, int repeat = 1) const;
};

// Of the gait cycles whose last frame `to` is followed by 1 to floor(max_trim x fps) + 1
// recorded frames (those a loop replaces; 8 at most at 15 fps), the one with the smallest
// mismatch; nothing when the clip does not end in
// locomotion (too slow, too short, no cycle under max_mismatch, NaN) or the arguments are out of
// range (fps in (0, 1000], num_joints >= 3). joints: [frames, num_joints, 3] world frame, Z up,
// metres; joint 0 is the pelvis. `glitch` (optional, [frames], nonzero = a frame that jumps from
// its predecessor): a cycle never spans one.
std::optional<LocomotionLoop> findLocomotionLoop(const float* joints, int frames, int num_joints,
                                                 double fps, const LocomotionLoopOptions& options,
                                                 const std::int32_t* glitch = nullptr);

// Carries `sequence` ([frames, points, 3] world frame, frames >= loop.to + 1) on past frame
// loop.to by `extra` frames of the loop: frame to + k is frame to + k - period moved by the
// loop's motion (frames it wrote itself included, so each cycle moves on once more). The frames
// after loop.to are replaced: the sequence ends up loop.to + 1 + extra frames long. Leaves the
// sequence as it is when the loop does not fit it (period < 1, from < 0, too few frames).
void extendByLoop(const LocomotionLoop& loop, int points, int extra, std::vector<float>* sequence);

}  // namespace mojo::engine
