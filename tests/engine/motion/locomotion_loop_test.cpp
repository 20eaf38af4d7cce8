#include "engine/motion/locomotion_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mojo::engine {
namespace {

constexpr double kFps = 15;
constexpr int kJoints = 6;

// A synthetic walk with an exact continuation: the pelvis moves at `speed` m/s along a heading
// turning at `turn_rate` rad/s (a circle, or a line when 0), and every joint swings forward and
// up with the gait's `period` s about its place in the body's frame (forward, left, up).
// [frames, kJoints, 3] world frame, Z up.
std::vector<float> syntheticWalk(int frames, double speed, double turn_rate, double period) {
  std::vector<float> out;
  const double heading0 = 0.3;
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    const double heading = heading0 + turn_rate * t;
    Eigen::Vector2d pelvis;
    if (turn_rate == 0) {
      pelvis = speed * t * Eigen::Vector2d(std::cos(heading0), std::sin(heading0));
    } else {
      const double r = speed / turn_rate;
      pelvis = r * Eigen::Vector2d(std::sin(heading) - std::sin(heading0),
                                   -(std::cos(heading) - std::cos(heading0)));
    }
    const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d left(-std::sin(heading), std::cos(heading));
    for (int j = 0; j < kJoints; ++j) {
      const double phase = 2 * M_PI * t / period + 1.1 * j;
      const double ahead = j == 0 ? 0 : 0.05 * j * std::sin(phase);
      const double side = 0.1 * (j % 3) - 0.1;
      const double up =
          j == 0 ? 0.95 + 0.02 * std::cos(2 * phase) : 0.2 * j + 0.04 * std::cos(phase);
      const Eigen::Vector2d xy = pelvis + ahead * forward + side * left;
      out.push_back(static_cast<float>(xy.x()));
      out.push_back(static_cast<float>(xy.y()));
      out.push_back(static_cast<float>(up));
    }
  }
  return out;
}

double maxDistance(const std::vector<float>& a, const std::vector<float>& b, int first_frame,
                   int frames) {
  double worst = 0;
  for (int f = first_frame; f < first_frame + frames; ++f) {
    for (int j = 0; j < kJoints; ++j) {
      const std::size_t i = (static_cast<std::size_t>(f) * kJoints + j) * 3;
      worst = std::max(worst, std::hypot(double{a[i]} - b[i], double{a[i + 1]} - b[i + 1],
                                         double{a[i + 2]} - b[i + 2]));
    }
  }
  return worst;
}

TEST(LocomotionLoop, CarriesAWalkOnAsItWouldHaveGoneOn) {
  // A 1 s gait cycle (15 frames) on a straight line and on a circle: the loop finds the cycle,
  // and the 3 s it appends to a 3 s clip equal the same walk recorded 6 s long.
  for (double turn_rate : {0.0, 0.4}) {
    SCOPED_TRACE(turn_rate);
    const std::vector<float> truth = syntheticWalk(90, 1.3, turn_rate, 1.0);
    std::vector<float> clip(truth.begin(), truth.begin() + 45 * kJoints * 3);
    auto loop = findLocomotionLoop(clip.data(), 45, kJoints, kFps, LocomotionLoopOptions{});
    ASSERT_TRUE(loop.has_value());
    EXPECT_EQ(loop->period(), 15);
    EXPECT_LT(loop->mismatch, 1e-5);
    EXPECT_NEAR(loop->yaw, turn_rate * 1.0, 1e-5);
    EXPECT_GE(loop->to, 45 - 2 - 7);  // followed by at most 0.5 s and a frame
    const int extra = 89 - loop->to;
    extendByLoop(*loop, kJoints, extra, &clip);
    ASSERT_EQ(clip.size(), truth.size());
    EXPECT_LT(maxDistance(clip, truth, loop->to + 1, extra), 1e-4);
  }
}

TEST(LocomotionLoop, AGaitBetweenFramesStaysSmoothAcrossTheSeams) {
  // A 1.1 s cycle (16.5 frames): no cycle is whole in frames, the best one is 16 or 17, and the
  // carried-on walk keeps the pace for 2 s, its steps between frames as long as the recorded
  // ones.
  const std::vector<float> truth = syntheticWalk(75, 1.2, 0.0, 1.1);
  std::vector<float> clip(truth.begin(), truth.begin() + 45 * kJoints * 3);
  auto loop = findLocomotionLoop(clip.data(), 45, kJoints, kFps, LocomotionLoopOptions{});
  ASSERT_TRUE(loop.has_value());
  EXPECT_TRUE(loop->period() == 16 || loop->period() == 17) << loop->period();
  extendByLoop(*loop, kJoints, 74 - loop->to, &clip);
  // The pelvis goes on at the recorded 1.2 m/s (the cycle's phase drifts by half a frame a
  // cycle, so the limbs do not stay on the true walk's frames).
  const auto pelvis = [&](int f) {
    return Eigen::Vector2d(clip[f * kJoints * 3], clip[f * kJoints * 3 + 1]);
  };
  EXPECT_NEAR((pelvis(loop->to + 30) - pelvis(loop->to)).norm() * kFps / 30, 1.2, 0.05);
  // The longest joint step between frames: recorded (frames 0-44), carried on (from the seam).
  const std::vector<float> truth_next(truth.begin() + kJoints * 3, truth.end());
  const std::vector<float> clip_next(clip.begin() + kJoints * 3, clip.end());
  double recorded_step = 0, seam_step = 0;
  for (int f = 0; f < 44; ++f)
    recorded_step = std::max(recorded_step, maxDistance(truth, truth_next, f, 1));
  for (int f = loop->to; f < loop->to + 30; ++f)
    seam_step = std::max(seam_step, maxDistance(clip, clip_next, f, 1));
  EXPECT_LT(seam_step, 1.25 * recorded_step);
}

TEST(LocomotionLoop, OnlyClipsThatEndInLocomotion) {
  LocomotionLoopOptions options;
  // Standing and swinging the arms: periodic, but the pelvis does not travel.
  const std::vector<float> standing = syntheticWalk(45, 0.0, 0.0, 1.0);
  EXPECT_FALSE(findLocomotionLoop(standing.data(), 45, kJoints, kFps, options).has_value());
  // A walk whose joints shake by 10 cm frame to frame: no cycle repeats.
  std::vector<float> shaking = syntheticWalk(45, 1.3, 0.0, 1.0);
  for (std::size_t i = 0; i < shaking.size(); ++i)
    shaking[i] += static_cast<float>(0.1 * std::sin(12.9898 * i) * std::cos(78.233 * i * i));
  EXPECT_FALSE(findLocomotionLoop(shaking.data(), 45, kJoints, kFps, options).has_value());
  // Too short for a cycle.
  const std::vector<float> walk = syntheticWalk(45, 1.3, 0.0, 1.0);
  EXPECT_FALSE(findLocomotionLoop(walk.data(), 10, kJoints, kFps, options).has_value());
  // Glitches: a cycle never spans one. With frame 25 jumping, the 15-frame cycle must start at
  // frame 26 or later; with frame 40 jumping too, no whole cycle is left.
  std::vector<std::int32_t> glitch(45, 0);
  glitch[25] = 1;
  auto loop = findLocomotionLoop(walk.data(), 45, kJoints, kFps, options, glitch.data());
  ASSERT_TRUE(loop.has_value());
  EXPECT_EQ(loop->period(), 15);
  EXPECT_GE(loop->from, 26);
  glitch[40] = 1;
  EXPECT_FALSE(
      findLocomotionLoop(walk.data(), 45, kJoints, kFps, options, glitch.data()).has_value());
  // A glitch on the last frame: the frame after the cycle is aligned too, so the cycle ends by
  // frame 42.
  std::fill(glitch.begin(), glitch.end(), 0);
  glitch[44] = 1;
  loop = findLocomotionLoop(walk.data(), 45, kJoints, kFps, options, glitch.data());
  ASSERT_TRUE(loop.has_value());
  EXPECT_LE(loop->to, 42);
  // A NaN pelvis at frame 40 rules out the cycles that reach it, not the others.
  std::vector<float> hole = walk;
  hole[40 * kJoints * 3] = std::nanf("");
  loop = findLocomotionLoop(hole.data(), 45, kJoints, kFps, options);
  ASSERT_TRUE(loop.has_value());
  EXPECT_TRUE(std::isfinite(loop->mismatch));
  EXPECT_LT(loop->to + 1, 40);
  // Out-of-range arguments.
  EXPECT_FALSE(findLocomotionLoop(walk.data(), 45, 2, kFps, options).has_value());
  EXPECT_FALSE(findLocomotionLoop(walk.data(), 45, kJoints, 0, options).has_value());
}

TEST(LocomotionLoop, ExtendReplacesTheFramesAfterTheCycle) {
  // One point; the loop: frames 1 .. 3 repeat, each time turned by 90 degrees about the origin
  // and moved 1 m along x. Frames 4 and 5 are replaced.
  std::vector<float> seq = {0, 0, 0, 1, 0, 0.1f, 2, 0, 0.2f, 3, 0, 0.3f, 99, 99, 99, 98, 98, 98};
  const LocomotionLoop loop{1, 3, M_PI / 2, Eigen::Vector2d(1, 0), 0};
  extendByLoop(loop, 1, 4, &seq);
  ASSERT_EQ(seq.size(), 3u * 8);
  auto at = [&](int f) { return Eigen::Vector3d(seq[3 * f], seq[3 * f + 1], seq[3 * f + 2]); };
  for (int f = 4; f <= 7; ++f) {
    const int repeat = (f - 2) / 2;  // frames 4, 5 from the recording, 6, 7 from frames 4, 5
    const int source = f - 2 * repeat;
    const Eigen::Vector3d want = loop.apply(Eigen::Vector3d(source, 0, 0.1 * source), repeat);
    EXPECT_TRUE(at(f).isApprox(want, 1e-6)) << f << ": " << at(f).transpose();
  }
  EXPECT_TRUE(at(3).isApprox(Eigen::Vector3d(3, 0, 0.3), 1e-6));  // the cycle's end is kept
  // A loop that does not fit leaves the sequence alone.
  std::vector<float> short_seq = {0, 0, 0, 1, 0, 0};
  extendByLoop(loop, 1, 4, &short_seq);
  EXPECT_EQ(short_seq.size(), 6u);
}

TEST(LocomotionLoop, OptionsAreChecked) {
  LocomotionLoopOptions o;
  EXPECT_TRUE(o.validate().ok());
  o.min_period = 2, o.max_period = 1;
  EXPECT_FALSE(o.validate().ok());
  o = {}, o.max_mismatch = 0;
  EXPECT_FALSE(o.validate().ok());
  o = {}, o.min_speed = -1;
  EXPECT_FALSE(o.validate().ok());
  const LocomotionLoop turn{0, 10, M_PI / 2, Eigen::Vector2d(1, 0), 0};
  EXPECT_TRUE(turn.apply(Eigen::Vector3d(1, 0, 2), 2).isApprox(Eigen::Vector3d(0, 1, 2)));
}

}  // namespace
}  // namespace mojo::engine
