// Retargeting real mocap onto the built-in body: joint correspondence by skeleton family, one
// shape and per-frame poses fitted to 30 frames of each clip; prints the joint errors and the
// stature found (the fitting issue's target: mean <= 2 cm).
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/fit/joint_fit.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/forward_kinematics.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TEST(SharedRetarget, RealClipsOntoTheBuiltinBody) {
  MOJO_REQUIRE_SHARED(shared);
  const BodyModel& model = test::builtinBody();
  const char* clips[] = {
      "cmu_mb/02/02_01.bvh.gz", "cmu_li2018/train/directing_traffic/directing_traffic_1.bvh.gz",
      "hdm05_bvh/bd/HDM_bd_kickLFront1Reps_001_120.bvh.gz",
      "hdm05_amc/train/6/HDM_bd_kickLFront1Reps_001_120.amc.gz", "cmu_daz/02/02_01.bvh.gz"};
  for (const char* rel : clips) {
    std::string path = shared + "/data/mocap/" + rel;
    if (!std::filesystem::exists(path)) {
      ADD_FAILURE() << "missing " << path;
      continue;
    }
    ClipLoadOptions options;
    options.repair = true;
    auto loaded = loadClip(path, options);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message();
    const Clip& clip = loaded->clip;
    std::string family;
    auto pairs = bodyCorrespondence(clip.skeleton, model, &family);
    ASSERT_TRUE(pairs.ok()) << rel << ": " << pairs.error().message();
    std::vector<std::vector<Eigen::Vector3d>> targets;
    const int frames = 30;
    for (int k = 0; k < frames; ++k) {
      int f = static_cast<int>(static_cast<long>(k) * (clip.numFrames() - 1) / (frames - 1));
      auto pose = forwardKinematics(clip, f);
      std::vector<Eigen::Vector3d> t;
      for (const auto& p : *pairs) t.push_back(pose[p.skeleton_joint].position);  // Y up, metres
      targets.push_back(t);
    }
    JointFitOptions fit_options;
    fit_options.max_iterations = 200;
    auto fit = fitJointsWindow(model, *pairs, targets, {}, fit_options);
    ASSERT_TRUE(fit.ok()) << fit.error().message();
    BodyPose rest = model.restPose();
    rest.betas = fit->betas;
    auto body = model.evaluate(rest);
    double lo = 1e9, hi = -1e9;
    for (const auto& v : body->vertices) lo = std::min(lo, v.y()), hi = std::max(hi, v.y());
    std::printf("retarget %-55s %-32s %2zu joints: mean %.1f mm, p95 %.1f mm, stature %.3f m\n",
                rel, family.c_str(), pairs->size(), fit->mean_error * 1e3, fit->p95_error * 1e3,
                hi - lo);
    // Per body joint: which correspondences carry the error.
    std::string worst;
    std::vector<std::pair<double, int>> per_joint;
    for (std::size_t c = 0; c < pairs->size(); ++c) {
      double sum = 0;
      for (int f = 0; f < frames; ++f) sum += fit->joint_errors[f * pairs->size() + c];
      per_joint.emplace_back(sum / frames, (*pairs)[c].body_joint);
    }
    std::sort(per_joint.rbegin(), per_joint.rend());
    for (int k = 0; k < 3; ++k) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), " %s %.0f mm",
                    model.arrays().joint_names[per_joint[k].second].c_str(),
                    per_joint[k].first * 1e3);
      worst += buf;
    }
    std::printf("  largest:%s\n", worst.c_str());
    EXPECT_LT(fit->mean_error, 0.05) << rel;
  }
}

}  // namespace
}  // namespace mojo::engine
