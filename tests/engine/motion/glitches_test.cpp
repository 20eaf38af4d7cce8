#include "engine/motion/glitches.h"

#include <gtest/gtest.h>

#include "engine/motion/rotation.h"

namespace mojo::engine {
namespace {

// A 10-joint chain walking at 1.5 m/s, every joint bent, at 120 fps.
Clip walking(int frames) {
  Clip clip;
  for (int j = 0; j < 10; ++j) {
    Joint joint{"j" + std::to_string(j), j - 1, Eigen::Vector3d(0, j ? 0.1 : 0.0, 0), {}, false};
    joint.channels = {Channel::kZRotation, Channel::kYRotation, Channel::kXRotation};
    clip.skeleton.addJoint(joint);
  }
  clip.fps = 120;
  clip.resize(frames);
  for (int f = 0; f < frames; ++f) {
    clip.translation(f, 0) = Eigen::Vector3d(1.5 * f / 120.0, 1.0, 0.3);
    for (int j = 1; j < 10; ++j)
      clip.rotation(f, j) = axisAngleToQuaternion(Eigen::Vector3d(0.1 + 0.001 * f, 0, 0));
  }
  return clip;
}

TEST(Glitches, CleanClipHasNone) { EXPECT_TRUE(detectGlitches(walking(200)).empty()); }

TEST(Glitches, SyntheticTPoseRootAtOriginAndJump) {
  Clip clip = walking(300);
  for (int j = 1; j < 10; ++j) clip.rotation(0, j) = Eigen::Quaterniond::Identity();
  clip.rotation(0, 3) = axisAngleToQuaternion(Eigen::Vector3d(0, 0, 0.3));  // cgspeed keeps a few
  clip.translation(1, 0) = clip.translation(2, 0) = Eigen::Vector3d::Zero();
  clip.translation(150, 0) += Eigen::Vector3d(0, 0.8, 0);
  auto g = detectGlitches(clip);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0].kind, GlitchKind::kSyntheticTPose);
  EXPECT_EQ(g[1].kind, GlitchKind::kRootAtOrigin);
  EXPECT_EQ(g[1].first_frame, 1);
  EXPECT_EQ(g[1].last_frame, 2);
  EXPECT_EQ(g[2].kind, GlitchKind::kRootJump);
  EXPECT_EQ(g[2].first_frame, 150);

  auto log = repairGlitches(&clip, g);
  EXPECT_EQ(clip.numFrames(), 297);
  EXPECT_EQ(clip.source.first_source_frame, 3);
  EXPECT_NEAR(clip.translation(147, 0).y(), 1.0, 1e-9);  // the jump is gone
  EXPECT_EQ(log.size(), 2u);
  EXPECT_TRUE(detectGlitches(clip).empty());
}

TEST(Glitches, LeadingCorruption) {
  Clip clip = walking(300);
  for (int f = 0; f < 5; ++f) clip.translation(f, 0).y() = -1.0;
  auto g = detectGlitches(clip);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].kind, GlitchKind::kLeadingCorruption);
  EXPECT_EQ(g[0].last_frame, 4);
  RepairOptions keep;
  keep.trim_leading = false;
  Clip copy = clip;
  repairGlitches(&copy, g, keep);
  EXPECT_EQ(copy.numFrames(), 300);
  repairGlitches(&clip, g);
  EXPECT_EQ(clip.numFrames(), 295);
}

TEST(Glitches, InvalidOptions) {
  GlitchOptions o;
  o.max_root_speed = 0;
  EXPECT_FALSE(o.validate().ok());
}

}  // namespace
}  // namespace mojo::engine
