#include "engine/fit/retarget.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "tests/engine/fit/walking_clip.h"
#include "tests/test_assets.h"

namespace mojo::engine {
namespace {

std::vector<JointCorrespondence> identityPairs() {
  std::vector<JointCorrespondence> pairs;
  for (int j = 0; j < 22; ++j) pairs.push_back(JointCorrespondence::joint(j, j));
  return pairs;
}

TEST(Retarget, FrameFitMatchesTheCeresWindowFit) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const BodyModel& m = test::builtinBody();
  BodyPose truth = m.restPose();
  for (int j = 1; j < 22; ++j)
    for (int k = 0; k < 3; ++k) truth.axis_angles[3 * j + k] = 0.25 * n(rng);
  truth.axis_angles[1] = 2.5;  // facing almost backwards
  truth.translation = Eigen::Vector3d(0.4, 0.05, -1.0);
  auto out = m.evaluateSubset(truth, {});
  std::vector<Eigen::Vector3d> targets(out->joints.begin(), out->joints.begin() + 22);
  const auto pairs = identityPairs();
  // From the torso alignment (the way the first frame of a clip starts).
  const BodyPose start = alignedRestPose(m, pairs, targets, {});
  // Its global orientation is within a radian of the truth's (the spine is bent at random).
  auto rot = [](const std::vector<double>& a) {
    const Eigen::Vector3d v(a[0], a[1], a[2]);
    return Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
  };
  EXPECT_LT(Eigen::AngleAxisd(rot(start.axis_angles).transpose() * rot(truth.axis_angles)).angle(),
            1.0);
  JointFitOptions o;
  o.pose_prior_weight = 1e-7;
  auto fast = fitJointsFrame(m, pairs, targets, start, o);
  ASSERT_TRUE(fast.ok()) << fast.error().message();
  EXPECT_LT(fast->mean_error, 1e-3);
  EXPECT_LT(fast->p95_error, 3e-3);
  o.fit_shape = false;
  auto slow = fitJointsWindow(m, pairs, {targets}, {start}, o);
  ASSERT_TRUE(slow.ok());
  EXPECT_NEAR(fast->mean_error, slow->mean_error, 1e-3);
  // Bad input.
  EXPECT_FALSE(fitJointsFrame(m, pairs, {}, start, o).ok());
  targets[3].x() = NAN;
  EXPECT_FALSE(fitJointsFrame(m, pairs, targets, start, o).ok());
}

TEST(Retarget, WalkingClipThroughShapeAndFrames) {
  const BodyModel& m = test::builtinBody();
  const Clip clip = test::walkingClip(m, 3.0, 15);
  auto targets = retargetTargets(clip, m);
  ASSERT_TRUE(targets.ok()) << targets.error().message();
  EXPECT_EQ(targets->family, "SMPL joints (AMASS)");
  EXPECT_EQ(targets->frames.size(), 46u);
  RetargetOptions o;
  auto betas = fitRetargetShape(m, {&*targets}, o);
  ASSERT_TRUE(betas.ok()) << betas.error().message();
  for (double b : *betas) EXPECT_LT(std::abs(b), 0.2);  // the clip is the mean body
  auto fit = retargetFrames(m, *targets, *betas, o);
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_EQ(fit->poses.size(), 46u);
  EXPECT_LT(fit->mean_error, 0.004);
  EXPECT_LT(fit->max_error, 0.02);
  EXPECT_EQ(fit->refits, 0);
  RetargetOptions bad;
  bad.shape_frames = 0;
  EXPECT_FALSE(fitRetargetShape(m, {&*targets}, bad).ok());
  EXPECT_FALSE(fitRetargetShape(m, {}, o).ok());
}

TEST(Retarget, SkeletonSignatureFollowsBoneLengths) {
  const BodyModel& m = test::builtinBody();
  Clip a = test::walkingClip(m, 1.0, 15), b = a;
  EXPECT_EQ(skeletonSignature(a.skeleton), skeletonSignature(b.skeleton));
  b.skeleton.mutableJoint(4).offset.y() -= 0.01;
  EXPECT_NE(skeletonSignature(a.skeleton), skeletonSignature(b.skeleton));
}

}  // namespace
}  // namespace mojo::engine

namespace mojo::engine {
namespace {

// A clip of the body's own skeleton with its upper arms 25 % longer and thighs 10 % shorter:
// the fitted bone-group scales undo that, the joints are matched to a few millimetres, and the
// walk's spine stays nearly straight.
TEST(Retarget, BoneGroupScalesFitTheSkeletonToTheBody) {
  const BodyModel& m = test::builtinBody();
  const Clip truth = test::walkingClip(m, 3.0, 15);
  Clip clip = truth;
  for (const auto& [joint, factor] :
       {std::pair<int, double>{18, 1.25}, {19, 1.25}, {4, 0.9}, {5, 0.9}}) {
    clip.skeleton.mutableJoint(joint).offset *= factor;
    for (int f = 0; f < clip.numFrames(); ++f) clip.translation(f, joint) *= factor;
  }
  auto targets = retargetTargets(clip, m);
  ASSERT_TRUE(targets.ok()) << targets.error().message();
  auto shape = fitRetargetShapeAndScales(m, {&*targets}, {});
  ASSERT_TRUE(shape.ok()) << shape.error().message();
  EXPECT_NEAR(shape->scales[kUpperArms], 0.8, 0.04);
  EXPECT_NEAR(shape->scales[kThighs], 1 / 0.9, 0.04);
  EXPECT_NEAR(shape->scales[kForearms], 1, 0.05);
  EXPECT_EQ(targets->scales, shape->scales);  // the clip's targets now use the fitted scales
  auto fit = retargetFrames(m, *targets, shape->betas, {});
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_LT(fit->mean_error, 0.006);
  for (const auto& b : spineBendStats(fit->poses, targets->source_spine_bend)) {
    EXPECT_LT(b.max, 20) << b.joint;
    EXPECT_EQ(b.share_over, 0) << b.joint;
  }
  // The scaled targets are the unscaled ones moved by the parts: a scale of 1 gives them back.
  targets->setScales(std::vector<double>(kRetargetBoneGroups, 1.0));
  for (std::size_t c = 0; c < targets->pairs.size(); ++c)
    EXPECT_LT((targets->frames[7][c] - targets->unscaled[7][c]).norm(), 1e-12);
}

// The spine and neck of a skeleton are matched along the body's chain: blended points that
// move with their carrier joint, at fractions in [0, 1].
TEST(Retarget, SpineChainCorrespondencesAreBlendsAlongTheBodysSpine) {
  const BodyModel& m = test::builtinBody();
  const Clip clip = test::walkingClip(m, 1.0, 15);
  auto pairs = bodyCorrespondence(clip.skeleton, m);
  ASSERT_TRUE(pairs.ok());
  int spine_points = 0;
  const auto rest = m.restJoints({});
  for (const auto& p : *pairs) {
    if (!p.spine_point) continue;
    ++spine_points;
    ASSERT_EQ(p.blend.size(), 2u);
    EXPECT_NEAR(p.blend[0].second + p.blend[1].second, 1, 1e-12);
    EXPECT_GE(p.blend[1].second, 0);
    EXPECT_EQ(m.arrays().parents[p.blend[1].first], p.blend[0].first);
    EXPECT_EQ(p.carrier, p.blend[0].first);
    const Eigen::Vector3d x = correspondencePoint(p, rest);
    EXPECT_GE(x.y(), rest[p.blend[0].first].y() - 0.03);
  }
  EXPECT_GE(spine_points, 1);  // the neck (spine joints below it are left to the prior)
  RetargetOptions bad;
  bad.spine_limit = -1;
  EXPECT_FALSE(bad.validate().ok());
}

}  // namespace
}  // namespace mojo::engine
