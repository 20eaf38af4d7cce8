// Fitting the built-in body to its own markers (synthetic truth): random plausible poses and
// shapes, markers with 0 and 5 mm noise.
#include "engine/fit/marker_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "engine/metrics/body_penetration.h"
#include "engine/util/thread_pool.h"
#include "tests/test_assets.h"

namespace mojo::engine {
namespace {

// A plausible pose: moderate rotations of every body joint, a random heading, a random shape.
BodyPose randomTruth(std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  BodyPose p = test::builtinBody().restPose();
  for (int j = 1; j < test::builtinBody().numJoints(); ++j) {
    for (int k = 0; k < 3; ++k) p.axis_angles[3 * j + k] = 0.25 * n(*rng);
  }
  p.axis_angles[1] = 3.0 * n(*rng);  // heading about +Y
  for (double& b : p.betas) b = n(*rng);
  p.translation = Eigen::Vector3d(n(*rng), 0.1 * n(*rng), n(*rng));
  return p;
}

struct Errors {
  double rmse, joint;
};

Errors fitOnce(const BodyPose& truth, const BodyPose& init, const MarkerLayout& layout,
               double noise, std::mt19937* rng) {
  const BodyModel& m = test::builtinBody();
  auto markers = m.evaluateSubset(truth, layout.vertex_ids)->vertices;
  std::normal_distribution<double> n(0.0, noise);
  if (noise > 0) {
    for (auto& v : markers) v += Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  }
  auto fit = fitMarkers(m, layout, markers, init);
  EXPECT_TRUE(fit.ok()) << (fit.ok() ? "" : fit.error().message());
  if (!fit.ok()) return {1, 1};
  auto a = m.evaluateSubset(truth, {})->joints, b = m.evaluateSubset(fit->pose, {})->joints;
  double worst = 0;
  for (int j = 0; j < 22; ++j) worst = std::max(worst, (a[j] - b[j]).norm());
  // RMSE against the noise-free markers.
  auto clean = m.evaluateSubset(truth, layout.vertex_ids)->vertices;
  auto fitted = m.evaluateSubset(fit->pose, layout.vertex_ids)->vertices;
  double sum = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) sum += (clean[i] - fitted[i]).squaredNorm();
  return {std::sqrt(sum / clean.size()), worst};
}

TEST(MarkerFit, WarmStartRecoversTheTruthWithoutNoise) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const MarkerLayout* layout :
       {&test::builtinLayout("CMU41"), &test::builtinLayout("SSM2_67")}) {
    for (int trial = 0; trial < 6; ++trial) {
      BodyPose truth = randomTruth(&rng);
      BodyPose init = truth;  // the previous frame: 0.1 rad and 3 cm away
      for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.1 * n(rng);
      init.translation += Eigen::Vector3d(0.03, -0.02, 0.03);
      Errors e = fitOnce(truth, init, *layout, 0.0, &rng);
      EXPECT_LT(e.rmse, 0.001) << layout->name << " trial " << trial;
      EXPECT_LT(e.joint, 0.005) << layout->name << " trial " << trial;
    }
  }
}

TEST(MarkerFit, FiveMillimetreNoise) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    BodyPose truth = randomTruth(&rng);
    BodyPose init = truth;
    for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.1 * n(rng);
    // 5 mm RMS marker displacement (per axis 5 / sqrt(3) mm); with 69 parameters and 201
    // residuals about sqrt(69 / 201) of it remains in the fit.
    Errors e = fitOnce(truth, init, test::builtinLayout("SSM2_67"), 0.005 / std::sqrt(3.0), &rng);
    EXPECT_LT(e.rmse, 0.004) << trial;
    EXPECT_LT(e.joint, 0.03) << trial;
  }
}

TEST(MarkerFit, FromTheRestPoseForGentlePoses) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    BodyPose truth = test::builtinBody().restPose();
    for (int j = 1; j < 22; ++j) {
      for (int k = 0; k < 3; ++k) truth.axis_angles[3 * j + k] = 0.15 * n(rng);
    }
    truth.axis_angles[1] = 0.5 * n(rng);
    truth.translation = Eigen::Vector3d(0.3, 0.0, -0.2);
    BodyPose init = test::builtinBody().restPose();
    Errors e = fitOnce(truth, init, test::builtinLayout("SSM2_67"), 0.0, &rng);
    EXPECT_LT(e.rmse, 0.001) << trial;
  }
}

TEST(MarkerFit, AnalyticAndAutomaticJacobiansReachTheSamePose) {
  const BodyModel& body = test::builtinBody();
  const MarkerLayout& ssm2 = test::builtinLayout("SSM2_67");
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    BodyPose truth = randomTruth(&rng);
    auto markers = body.evaluateSubset(truth, ssm2.vertex_ids)->vertices;
    for (auto& v : markers)
      v += 0.003 * Eigen::Vector3d(n(rng), n(rng), n(rng));  // a non-zero optimum
    BodyPose init = truth;
    for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.1 * n(rng);
    MarkerFitOptions analytic, automatic;
    automatic.analytic_jacobian = false;
    auto a = fitMarkers(body, ssm2, markers, init, analytic);
    auto b = fitMarkers(body, ssm2, markers, init, automatic);
    ASSERT_TRUE(a.ok() && b.ok());
    // The same optimum: equal marker fit (poorly constrained twists may differ a little).
    EXPECT_NEAR(a->rmse, b->rmse, 2e-5) << trial;
    auto pa = body.evaluateSubset(a->pose, ssm2.vertex_ids)->vertices;
    auto pb = body.evaluateSubset(b->pose, ssm2.vertex_ids)->vertices;
    double worst = 0;
    for (std::size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, (pa[i] - pb[i]).norm());
    EXPECT_LT(worst, 5e-4) << trial;
  }
}

// The built-in body with random pose-corrective directions (as SMPL-X's posedirs, dense):
// the analytic path must reach Ceres' optimum on it, noise on the markers so that the optimum's
// residuals (and so the correctives' share of the gradient) are not zero.
TEST(MarkerFit, AnalyticCorrectivesReachTheAutomaticDifferentiationOptimum) {
  const BodyModel& builtin = test::builtinBody();
  const MarkerLayout& cmu41 = test::builtinLayout("CMU41");
  BodyModelArrays a = builtin.arrays();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  a.posedirs.resize(static_cast<std::size_t>(a.num_vertices) * 3 * 9 * (a.num_joints - 1));
  for (double& v : a.posedirs) v = 0.004 * u(rng);
  const BodyModel model = std::move(BodyModel::fromArrays(a)).value();
  ASSERT_TRUE(model.hasPoseCorrectives());
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 2; ++trial) {
    BodyPose truth = model.restPose();
    for (int k = 3; k < 66; ++k) truth.axis_angles[k] = 0.25 * n(rng);
    auto markers = model.evaluateSubset(truth, cmu41.vertex_ids)->vertices;
    // Without the correctives the same pose puts the markers elsewhere: they matter here.
    auto plain = builtin.evaluateSubset(truth, cmu41.vertex_ids)->vertices;
    double moved = 0;
    for (std::size_t i = 0; i < markers.size(); ++i)
      moved = std::max(moved, (markers[i] - plain[i]).norm());
    EXPECT_GT(moved, 0.01) << trial;
    for (auto& v : markers) v += 0.003 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    BodyPose init = truth;
    for (int k = 0; k < 66; ++k) init.axis_angles[k] += 0.05 * n(rng);
    MarkerFitOptions analytic, automatic;
    automatic.analytic_jacobian = false;
    auto fa = fitMarkers(model, cmu41, markers, init, analytic);
    auto fb = fitMarkers(model, cmu41, markers, init, automatic);
    ASSERT_TRUE(fa.ok() && fb.ok());
    EXPECT_NEAR(fa->rmse, fb->rmse, 2e-5) << trial;
    EXPECT_LT(fa->rmse, 0.004) << trial;
    auto pa = model.evaluateSubset(fa->pose, cmu41.vertex_ids)->vertices;
    auto pb = model.evaluateSubset(fb->pose, cmu41.vertex_ids)->vertices;
    double worst = 0;
    for (std::size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, (pa[i] - pb[i]).norm());
    EXPECT_LT(worst, 5e-4) << trial;
    // The analytic path without the corrective Jacobian would stop elsewhere: the fitted pose
    // is better for the model with correctives than the same fit on the plain body.
    auto plain_fit = fitMarkers(builtin, cmu41, markers, init, analytic);
    ASSERT_TRUE(plain_fit.ok());
    EXPECT_LT(fa->rmse, plain_fit->rmse) << trial;
  }
}

// Contacts (MarkerFitOptions::contacts) on the MakeHuman body: markers of a pose whose
// forearms are inside the torso, or whose feet are below the floor, fitted with and without
// contacts. The fit keeps to the markers elsewhere.
struct ContactCase {
  BodyPose truth;
  double floor = -10;  // model y
};

PenetrationProbe contactProbe(const BodyModel& m) {
  PenetrationOptions po;
  po.ground_stride = 8;
  po.limb_stride = 4;
  return std::move(PenetrationProbe::make(m, po)).value();
}

FramePenetration penetrationOf(const BodyModel& m, const BodyPose& pose, double floor) {
  auto probe = PenetrationProbe::make(m, PenetrationOptions());  // the metric's probe
  return probe->measure(m.evaluateSubset(pose, probe->vertexIds())->vertices, floor);
}

TEST(MarkerFit, ContactsPushForearmsOutOfTheTorso) {
  const BodyModel& m = test::shippedBody(test::kMakeHumanBody);
  const MarkerLayout& layout = test::shippedLayout(test::kMakeHumanBody, "CMU41");
  const PenetrationProbe probe = contactProbe(m);
  // The first seeded random pose with its forearms well inside the torso.
  BodyPose truth = m.restPose();
  std::mt19937 rng;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int seed = 0; seed < 2000; ++seed) {
    rng.seed(seed);
    for (int k = 3; k < 66; ++k) truth.axis_angles[k] = 0.6 * n(rng);
    if (penetrationOf(m, truth, -10).limb_vertices_inside >= 30) break;
  }
  const int inside_truth = penetrationOf(m, truth, -10).limb_vertices_inside;
  ASSERT_GE(inside_truth, 30);
  auto markers = m.evaluateSubset(truth, layout.vertex_ids)->vertices;
  MarkerFitOptions plain;
  auto without = fitMarkers(m, layout, markers, truth, plain);
  ASSERT_TRUE(without.ok());
  EXPECT_EQ(without->contacts, 0);
  EXPECT_GE(penetrationOf(m, without->pose, -10).limb_vertices_inside, inside_truth / 2);
  MarkerFitOptions with = plain;
  with.contacts = &probe;
  auto fit = fitMarkers(m, layout, markers, truth, with);
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_GT(fit->contacts, 0);
  EXPECT_LE(penetrationOf(m, fit->pose, -10).limb_vertices_inside, inside_truth / 5);
  EXPECT_LT(fit->rmse, 0.03);  // the markers still hold the body
}

TEST(MarkerFit, ContactsKeepTheBodyAboveTheFloor) {
  const BodyModel& m = test::shippedBody(test::kMakeHumanBody);
  const MarkerLayout& layout = test::shippedLayout(test::kMakeHumanBody, "CMU41");
  const PenetrationProbe probe = contactProbe(m);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  BodyPose truth = m.restPose();
  for (int k = 3; k < 66; ++k) truth.axis_angles[k] = 0.2 * n(rng);
  // The floor 2 cm above the pose's lowest vertex: the markers put the feet through it.
  const auto all = m.evaluate(truth)->vertices;
  double lowest = 1e9;
  for (const auto& v : all) lowest = std::min(lowest, v.y());
  const double floor = lowest + 0.02;
  auto markers = m.evaluateSubset(truth, layout.vertex_ids)->vertices;
  MarkerFitOptions o;
  auto without = fitMarkers(m, layout, markers, truth, o);
  ASSERT_TRUE(without.ok());
  EXPECT_GT(penetrationOf(m, without->pose, floor).below_floor, 0.015);
  o.contacts = &probe;
  o.floor_height = floor;
  auto fit = fitMarkers(m, layout, markers, truth, o);
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_GT(fit->contacts, 0);
  EXPECT_LT(penetrationOf(m, fit->pose, floor).below_floor, 0.005);
  EXPECT_LT(fit->rmse, 0.03);
  // Nothing touches (a near-rest pose, the floor below it): the same pose as without contacts.
  BodyPose gentle = m.restPose();
  for (int k = 3; k < 66; ++k) gentle.axis_angles[k] = 0.05 * n(rng);
  auto gentle_markers = m.evaluateSubset(gentle, layout.vertex_ids)->vertices;
  o.floor_height = lowest - 0.05;
  auto free = fitMarkers(m, layout, gentle_markers, gentle, o);
  ASSERT_TRUE(free.ok());
  EXPECT_EQ(free->contacts, 0);
  o.contacts = nullptr;
  auto plain = fitMarkers(m, layout, gentle_markers, gentle, o);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(free->pose.axis_angles, plain->pose.axis_angles);
}

TEST(MarkerFit, ContactOptionsAreChecked) {
  const BodyModel& m = test::shippedBody(test::kMakeHumanBody);
  const PenetrationProbe probe = contactProbe(m);
  MarkerFitOptions o;
  o.contacts = &probe;
  EXPECT_TRUE(o.validate().ok());
  o.analytic_jacobian = false;  // the Ceres reference path has no contacts
  EXPECT_FALSE(o.validate().ok());
  o = MarkerFitOptions();
  o.contact_margin = -0.01;
  EXPECT_FALSE(o.validate().ok());
  o = MarkerFitOptions();
  o.floor_height = std::nan("");
  EXPECT_FALSE(o.validate().ok());
  o = MarkerFitOptions();
  o.contact_rounds = 11;
  EXPECT_FALSE(o.validate().ok());
}

TEST(MarkerFit, BadInput) {
  const BodyModel& m = test::builtinBody();
  const MarkerLayout& cmu41 = test::builtinLayout("CMU41");
  auto markers = m.evaluateSubset(m.restPose(), cmu41.vertex_ids)->vertices;
  auto wrong = markers;
  wrong.pop_back();
  EXPECT_FALSE(fitMarkers(m, cmu41, wrong, m.restPose()).ok());
  auto nan = markers;
  nan[3].x() = std::nan("");
  auto r = fitMarkers(m, cmu41, nan, m.restPose());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find(cmu41.names[3]), std::string::npos);
  MarkerFitOptions o;
  o.pose_prior_weight = -1;
  EXPECT_FALSE(fitMarkers(m, cmu41, markers, m.restPose(), o).ok());
  BodyPose short_pose = m.restPose();
  short_pose.axis_angles.resize(6);
  EXPECT_FALSE(fitMarkers(m, cmu41, markers, short_pose).ok());
}

TEST(MarkerFit, BatchOnAThreadPoolKeepsFailuresInTheirSlot) {
  const BodyModel& model = test::builtinBody();
  const MarkerLayout& cmu41 = test::builtinLayout("CMU41");
  std::mt19937 rng(11);
  std::vector<std::vector<Eigen::Vector3d>> targets;
  std::vector<BodyPose> inits, truths;
  for (int k = 0; k < 6; ++k) {
    BodyPose truth = randomTruth(&rng);
    targets.push_back(model.evaluateSubset(truth, cmu41.vertex_ids)->vertices);
    BodyPose init = truth;
    for (int i = 3; i < 66; ++i) init.axis_angles[i] += 0.05;
    inits.push_back(init);
  }
  targets[3][5].x() = std::nan("");
  ThreadPool pool(2);
  auto fits = fitMarkersBatch(model, cmu41, targets, inits, {}, &pool);
  ASSERT_EQ(fits.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    if (k == 3) {
      ASSERT_FALSE(fits[k].ok());
      EXPECT_NE(fits[k].error().message().find("not finite"), std::string::npos);
    } else {
      ASSERT_TRUE(fits[k].ok()) << k;
      EXPECT_LT(fits[k]->rmse, 1e-3);
      // The same as a fit on the caller's thread.
      auto single = fitMarkers(model, cmu41, targets[k], inits[k]);
      EXPECT_EQ(single->pose.axis_angles, fits[k]->pose.axis_angles);
    }
  }
  inits.pop_back();
  for (const auto& f : fitMarkersBatch(model, cmu41, targets, inits, {}, nullptr))
    EXPECT_FALSE(f.ok());
}

}  // namespace
}  // namespace mojo::engine
