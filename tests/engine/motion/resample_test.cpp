#include "engine/motion/resample.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"

namespace mojo::engine {
namespace {

// A two-bone arm swinging smoothly (1 Hz) while the root walks forward, at `fps`.
Clip swingClip(double fps, double seconds) {
  Clip clip;
  Joint root{"root",
             -1,
             Eigen::Vector3d::Zero(),
             {Channel::kXPosition, Channel::kYPosition, Channel::kZPosition, Channel::kZRotation,
              Channel::kYRotation, Channel::kXRotation}};
  Joint upper{"upper",
              0,
              Eigen::Vector3d(0, 1, 0),
              {Channel::kZRotation, Channel::kYRotation, Channel::kXRotation}};
  Joint lower{"lower",
              1,
              Eigen::Vector3d(0, 0.3, 0),
              {Channel::kZRotation, Channel::kYRotation, Channel::kXRotation}};
  Joint tip{"tip", 2, Eigen::Vector3d(0, 0.3, 0), {}, true};
  clip.skeleton.addJoint(root);
  clip.skeleton.addJoint(upper);
  clip.skeleton.addJoint(lower);
  clip.skeleton.addJoint(tip);
  clip.fps = fps;
  int frames = static_cast<int>(std::round(seconds * fps)) + 1;
  clip.resize(frames);
  for (int f = 0; f < frames; ++f) {
    double t = f / fps;
    clip.translation(f, 0) = Eigen::Vector3d(1.2 * t, 0.9, 0.0);
    clip.rotation(f, 0) = axisAngleToQuaternion(Eigen::Vector3d(0, 0.3 * t, 0));
    clip.rotation(f, 1) = axisAngleToQuaternion(Eigen::Vector3d(0, 0, 0.8 * std::sin(2 * kPi * t)));
    clip.rotation(f, 2) =
        axisAngleToQuaternion(Eigen::Vector3d(0.5 + 0.4 * std::cos(2 * kPi * t), 0, 0));
  }
  return clip;
}

TEST(Resample, From120To15KeepsTheFramesAtTheSameTimes) {
  Clip clip = swingClip(120, 4.0);
  auto out = resampleClip(clip, {15.0});
  ASSERT_TRUE(out.ok()) << out.error().message();
  EXPECT_EQ(out->fps, 15.0);
  EXPECT_EQ(out->numFrames(), 61);  // 4 s -> frames at 0, 1/15, ..., 4
  auto a = worldPositions(clip), b = worldPositions(*out);
  for (int k = 0; k < out->numFrames(); ++k) {
    for (int j = 0; j < clip.numJoints(); ++j) {
      EXPECT_LT((b[k * 4 + j] - a[(8 * k) * 4 + j]).norm(), 1e-12);
    }
  }
}

TEST(Resample, OffGridRatesFollowTheJointPaths) {
  // 120 -> 50 fps: every output time falls between input frames; compare with the analytic clip.
  Clip clip = swingClip(120, 3.0);
  auto out = resampleClip(clip, {50.0});
  ASSERT_TRUE(out.ok());
  Clip truth = swingClip(50, 3.0);
  ASSERT_EQ(out->numFrames(), truth.numFrames());
  auto b = worldPositions(*out), t = worldPositions(truth);
  double worst = 0;
  for (std::size_t i = 0; i < b.size(); ++i) worst = std::max(worst, (b[i] - t[i]).norm());
  EXPECT_LT(worst, 1e-3);  // metres
}

TEST(Resample, DownAndUpAgainStaysClose) {
  Clip clip = swingClip(120, 2.0);
  auto down = resampleClip(clip, {15.0});
  auto up = resampleClip(*down, {120.0});
  ASSERT_TRUE(up.ok());
  ASSERT_EQ(up->numFrames(), clip.numFrames());
  auto a = worldPositions(clip), b = worldPositions(*up);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  EXPECT_LT(worst, 0.02);  // 2 cm for a 1 Hz swing sampled at 15 fps
}

TEST(Resample, InvalidOptions) {
  Clip clip = swingClip(120, 1.0);
  EXPECT_FALSE(resampleClip(clip, {0.0}).ok());
  EXPECT_FALSE(resampleClip(clip, {-5.0}).ok());
  EXPECT_FALSE(resampleClip(clip, {std::nan("")}).ok());
  Clip empty;
  empty.skeleton = clip.skeleton;
  empty.fps = 120;
  EXPECT_FALSE(resampleClip(empty, {15.0}).ok());
}

}  // namespace
}  // namespace mojo::engine
