#include "engine/export/body_motion.h"

#include <gtest/gtest.h>

namespace mojo::engine {
namespace {

TEST(BodyMotion, PredictionArraysBecomeHistoryAndSamples) {
  // J = 1 joint, P = 2 history frames, K = 2 samples of F = 3 frames, 2 of them ready. Values
  // encode (sample, frame): axis-angle x = 10 k + f, translation y = 100 k + f.
  const std::vector<float> hp = {0.5f, 0, 0, 0.6f, 0, 0}, ht = {0, 1, 0, 0, 2, 0};
  std::vector<float> poses, trans;
  for (int k = 0; k < 2; ++k)
    for (int f = 0; f < 3; ++f) {
      poses.insert(poses.end(), {float(10 * k + f), 0, 0});
      trans.insert(trans.end(), {0, float(100 * k + f), 0});
    }
  const PredictionPoseArrays<float> a{hp, ht, poses, trans, 2, 3, 2, 1};
  const std::vector<double> betas = {0.25};
  GltfMotion m = predictionMotion(a, betas);
  ASSERT_EQ(m.history.size(), 2u);
  EXPECT_FLOAT_EQ(m.history[1].axis_angles[0], 0.6f);
  EXPECT_DOUBLE_EQ(m.history[1].translation.y(), 2.0);
  ASSERT_EQ(m.samples.size(), 2u);
  ASSERT_EQ(m.samples[1].size(), 2u);  // frames_ready
  EXPECT_DOUBLE_EQ(m.samples[1][1].axis_angles[0], 11.0);
  EXPECT_DOUBLE_EQ(m.samples[1][1].translation.y(), 101.0);
  EXPECT_EQ(m.samples[1][1].betas, betas);
  EXPECT_EQ(m.sample_names[1], "sample_2");
  // Solo: only sample 2, still named after its number.
  GltfMotion solo = predictionMotion(a, betas, 2);
  ASSERT_EQ(solo.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(solo.samples[0][0].axis_angles[0], 10.0);
  EXPECT_EQ(solo.sample_names[0], "sample_2");
}

TEST(BodyMotion, LayoutNames) {
  EXPECT_EQ(*parseGltfLayout("animations"), GltfLayout::kAnimationPerSample);
  EXPECT_EQ(*parseGltfLayout("side-by-side"), GltfLayout::kSideBySide);
  auto bad = parseGltfLayout("grid");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("\"grid\""), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
