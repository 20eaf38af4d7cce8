#include "engine/fit/pose_prior.h"

#include <gtest/gtest.h>

#include <random>

#include "engine/fit/marker_fit.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

std::vector<std::vector<double>> gaussianPoses(int n, int joints, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::vector<std::vector<double>> out;
  for (int i = 0; i < n; ++i) {
    std::vector<double> p(3 * joints);
    for (int j = 0; j < joints; ++j) {
      const double a = g(rng), b = g(rng), c = g(rng);
      // Joint j: mean (0.1 j, 0, -0.2), correlated first two components.
      p[3 * j] = 0.1 * j + 0.3 * a;
      p[3 * j + 1] = 0.2 * a + 0.1 * b;
      p[3 * j + 2] = -0.2 + 0.05 * c;
    }
    out.push_back(p);
  }
  return out;
}

TEST(PosePrior, LearnsMeanCovarianceAndLimits) {
  PosePriorLearnOptions o;
  o.variance_floor = 1e-6;
  auto prior = learnPosePrior(gaussianPoses(20000, 4, 1), o);
  ASSERT_TRUE(prior.ok()) << prior.error().message();
  ASSERT_EQ(prior->numJoints(), 4);
  EXPECT_NEAR(prior->mean[2][0], 0.2, 0.01);
  EXPECT_NEAR(prior->mean[2][2], -0.2, 0.01);
  EXPECT_NEAR(prior->covariance[1](0, 0), 0.09, 0.005);
  EXPECT_NEAR(prior->covariance[1](0, 1), 0.06, 0.005);  // 0.3 * 0.2
  EXPECT_NEAR(prior->covariance[1](1, 1), 0.05, 0.005);  // 0.04 + 0.01
  // Limits: beyond the 0.1 % quantiles by the margin (about 3.1 sigma + 0.15).
  EXPECT_NEAR(prior->upper[0][2], -0.2 + 3.1 * 0.05 + 0.15, 0.03);
  EXPECT_NEAR(prior->lower[0][0], -3.1 * 0.3 - 0.15, 0.06);
  EXPECT_NEAR(prior->mahalanobis(3, prior->mean[3]), 0, 1e-12);
}

TEST(PosePrior, SavesAndLoadsAndRefusesBadFiles) {
  auto prior = learnPosePrior(gaussianPoses(200, 22, 2));
  ASSERT_TRUE(prior.ok());
  prior->source = "test";
  test::TempDir dir;
  ASSERT_TRUE(savePosePrior(*prior, dir.file("p.json")).ok());
  auto back = loadPosePrior(dir.file("p.json"));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->source, "test");
  EXPECT_EQ(back->samples, 200);
  EXPECT_LT((back->covariance[5] - prior->covariance[5]).norm(), 1e-12);

  test::writeFile(dir.file("bad1.json"), "{\"format\": \"mojo-pose-prior\", \"version\": 1");
  EXPECT_FALSE(loadPosePrior(dir.file("bad1.json")).ok());
  test::writeFile(dir.file("bad2.json"), "{\"format\": \"something\", \"version\": 1}");
  EXPECT_NE(loadPosePrior(dir.file("bad2.json")).error().message().find("format"),
            std::string::npos);
  // Mistyped format or version fields, or no object at all: a message, never an exception.
  for (const char* text : {"{\"format\": 3, \"version\": 1}", "[1, 2]",
                           "{\"format\": \"mojo-pose-prior\", \"version\": \"1\"}"}) {
    test::writeFile(dir.file("typed.json"), text);
    auto typed = loadPosePrior(dir.file("typed.json"));
    ASSERT_FALSE(typed.ok()) << text;
    EXPECT_NE(typed.error().message().find("typed.json"), std::string::npos) << text;
  }
  test::writeFile(
      dir.file("bad3.json"),
      "{\"format\": \"mojo-pose-prior\", \"version\": 1, \"joints\": [{\"mean\": [0,0,0], "
      "\"covariance\": [1,0,0,0,-1,0,0,0,1], \"lower\": [0,0,0], \"upper\": [1,1,1]}]}");
  auto bad3 = loadPosePrior(dir.file("bad3.json"));
  ASSERT_FALSE(bad3.ok());
  EXPECT_NE(bad3.error().message().find("joints[0].covariance"), std::string::npos);
  EXPECT_FALSE(learnPosePrior(gaussianPoses(5, 3, 1)).ok());
  auto ragged = gaussianPoses(20, 3, 1);
  ragged[7].pop_back();
  EXPECT_NE(learnPosePrior(ragged).error().message().find("pose 7"), std::string::npos);
}

TEST(PosePrior, LimitsPullAFitBackAndAccuracyHolds) {
  const BodyModel& model = test::builtinBody();
  const MarkerLayout& layout = test::builtinLayout("CMU41");
  const int J = model.numJoints();
  // A prior centred on zero with wide limits, except the left knee (joint 4) limited to
  // [-0.1, 0.1] about x.
  auto prior = learnPosePrior(gaussianPoses(500, J, 3));
  ASSERT_TRUE(prior.ok());
  for (int j = 0; j < J; ++j) {
    prior->mean[j].setZero();
    prior->covariance[j] = Eigen::Matrix3d::Identity();
    prior->lower[j].setConstant(-3);
    prior->upper[j].setConstant(3);
  }
  prior->lower[4].x() = -0.1;
  prior->upper[4].x() = 0.1;
  BodyPose truth = model.restPose();
  truth.axis_angles[3 * 4] = 0.8;  // bent knee: outside the limit
  truth.axis_angles[3 * 16 + 2] = -0.9;
  auto out = model.evaluateSubset(truth, layout.vertex_ids);
  MarkerFitOptions o;
  o.pose_prior = &*prior;
  auto free_fit = fitMarkers(model, layout, out->vertices, model.restPose(), o);
  ASSERT_TRUE(free_fit.ok()) << free_fit.error().message();
  o.joint_limit_weight = 10.0;  // strong limits
  auto limited = fitMarkers(model, layout, out->vertices, model.restPose(), o);
  ASSERT_TRUE(limited.ok()) << limited.error().message();
  EXPECT_LT(limited->pose.axis_angles[3 * 4], 0.2);   // held near the limit
  EXPECT_GT(free_fit->pose.axis_angles[3 * 4], 0.1);  // the default weight lets data win
  EXPECT_LT(std::abs(free_fit->pose.axis_angles[3 * 16 + 2] + 0.9), 0.05);
  PosePrior small = *prior;
  small.mean.resize(5);
  o.pose_prior = &small;
  EXPECT_FALSE(fitMarkers(model, layout, out->vertices, model.restPose(), o).ok());
}

}  // namespace
}  // namespace mojo::engine
