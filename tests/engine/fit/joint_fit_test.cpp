#include "engine/fit/joint_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/test_assets.h"

namespace mojo::engine {
namespace {

TEST(JointFit, RecoversShapeAndPosesFromJointPositions) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  const BodyModel& m = test::builtinBody();
  std::vector<double> betas(m.numShapes());
  for (double& b : betas) b = n(rng);
  std::vector<JointCorrespondence> pairs;
  for (int j = 0; j < 22; ++j) pairs.push_back(JointCorrespondence::joint(j, j));
  std::vector<std::vector<Eigen::Vector3d>> targets;
  std::vector<BodyPose> truth;
  for (int f = 0; f < 6; ++f) {
    BodyPose p = m.restPose();
    p.betas = betas;
    for (int j = 1; j < 22; ++j) {
      for (int k = 0; k < 3; ++k) p.axis_angles[3 * j + k] = 0.3 * n(rng);
    }
    p.axis_angles[1] = n(rng);
    p.translation = Eigen::Vector3d(n(rng), 0, n(rng));
    auto out = m.evaluateSubset(p, {});
    targets.emplace_back(out->joints.begin(), out->joints.begin() + 22);
    truth.push_back(p);
  }
  JointFitOptions options;
  options.pose_prior_weight = 1e-7;
  options.shape_prior_weight = 1e-7;
  options.max_iterations = 400;
  auto fit = fitJointsWindow(m, pairs, targets, {}, options);
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_LT(fit->mean_error, 0.002);
  // Stature follows the shape: compare rest heights of the truth and the fit.
  auto height = [&](const std::vector<double>& b) {
    BodyPose p = m.restPose();
    p.betas = b;
    auto v = m.evaluate(p)->vertices;
    double lo = 1e9, hi = -1e9;
    for (const auto& x : v) lo = std::min(lo, x.y()), hi = std::max(hi, x.y());
    return hi - lo;
  };
  EXPECT_NEAR(height(fit->betas), height(betas), 0.02);
}

// The cone limit on spine and neck angles (JointFitOptions::spine_angle_limit): joint targets
// of a neck bent 60 degrees forward, fitted per frame; without the limit the fit bends the neck
// as far, with a 30-degree limit no spine or neck joint goes much beyond 30 degrees (the rest of
// the bend moves to the joint residuals and the head joint, which is not limited).
TEST(JointFit, SpineAngleLimitIsACone) {
  const BodyModel& m = test::shippedBody(test::kMakeHumanBody);
  std::vector<JointCorrespondence> pairs;
  for (int j = 0; j < 22; ++j) pairs.push_back(JointCorrespondence::joint(j, j));
  BodyPose truth = m.restPose();
  // 60 degrees about an oblique axis: each axis-angle component stays under 30 degrees, so
  // a per-component box limit of 30 degrees would not hold it.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 0, 1).normalized();
  for (int k = 0; k < 3; ++k) truth.axis_angles[3 * 12 + k] = 60 * M_PI / 180 * axis[k];
  auto out = m.evaluateSubset(truth, {});
  std::vector<Eigen::Vector3d> targets(out->joints.begin(), out->joints.begin() + 22);
  JointFitOptions o;
  o.fit_shape = false;
  o.pose_prior_weight = 1e-6;
  auto free = fitJointsFrame(m, pairs, targets, m.restPose(), o);
  ASSERT_TRUE(free.ok()) << free.error().message();
  auto angle = [](const BodyPose& p, int j) {
    return Eigen::Vector3d(p.axis_angles[3 * j], p.axis_angles[3 * j + 1], p.axis_angles[3 * j + 2])
               .norm() *
           180 / M_PI;
  };
  EXPECT_GT(angle(free->poses[0], 12), 50);
  o.spine_angle_limit = 30 * M_PI / 180;
  auto limited = fitJointsFrame(m, pairs, targets, m.restPose(), o);
  ASSERT_TRUE(limited.ok());
  for (int j : {3, 6, 9, 12}) EXPECT_LT(angle(limited->poses[0], j), 31.5) << "joint " << j;
  EXPECT_GT(limited->mean_error, free->mean_error);
  o.spine_angle_limit = -1;
  EXPECT_FALSE(fitJointsFrame(m, pairs, targets, m.restPose(), o).ok());
}

TEST(JointFit, CorrespondenceByFamilyAndByName) {
  Skeleton s;
  const char* names[] = {"Hips",       "UpperLeg_L", "LowerLeg_L", "Foot_L",     "UpperLeg_R",
                         "LowerLeg_R", "Foot_R",     "Spine",      "Chest",      "Neck",
                         "Head",       "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L",
                         "Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R"};
  const int parents[] = {-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 9, 8, 11, 12, 13, 8, 15, 16, 17};
  for (int i = 0; i < 19; ++i)
    s.addJoint(Joint{names[i], parents[i], Eigen::Vector3d(0, 0.1, 0), {}, false});
  std::string family;
  auto pairs = bodyCorrespondence(s, test::builtinBody(), &family);
  ASSERT_TRUE(pairs.ok()) << pairs.error().message();
  EXPECT_EQ(family, "name matching");
  std::map<int, std::string> by_body;
  for (const auto& p : *pairs) by_body[p.body_joint] = s.joint(p.skeleton_joint).name;
  EXPECT_EQ(by_body[1], "UpperLeg_L");   // left_hip
  EXPECT_EQ(by_body[5], "LowerLeg_R");   // right_knee
  EXPECT_EQ(by_body[18], "LowerArm_L");  // left_elbow
  EXPECT_EQ(by_body[21], "Hand_R");      // right_wrist
  Skeleton tiny;
  tiny.addJoint(Joint{"a", -1, Eigen::Vector3d::Zero(), {}, false});
  EXPECT_FALSE(bodyCorrespondence(tiny, test::builtinBody()).ok());
}

TEST(JointFit, BadInput) {
  std::vector<JointCorrespondence> pairs = {JointCorrespondence::joint(0, 0)};
  EXPECT_FALSE(fitJointsWindow(test::builtinBody(), pairs, {}).ok());
  EXPECT_FALSE(
      fitJointsWindow(test::builtinBody(), pairs, {{Eigen::Vector3d(std::nan(""), 0, 0)}}).ok());
  EXPECT_FALSE(fitJointsWindow(test::builtinBody(), pairs, {{}}).ok());
}

}  // namespace
}  // namespace mojo::engine
