#include "engine/metrics/motion_realism.h"

#include <gtest/gtest.h>

#include "engine/metrics/motion_category.h"

namespace mojo::engine {
namespace {

TEST(MotionRealism, MeanMotionPerFrameAveragesSamplesAndPoints) {
  // K = 2 samples, T = 3 frames, N = 2 points (D = 6). Sample 0: both points move 1 m along x a
  // frame; sample 1: point 0 stands, point 1 moves 3-4-5 (5 m) in the first step, then stands.
  const std::vector<float> seq = {
      0, 0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 2, 0, 0, 2, 0, 0,  // sample 0
      0, 0, 0, 0, 0, 0, 0, 0, 0, 3, 4, 0, 0, 0, 0, 3, 4, 0,  // sample 1
  };
  const auto m = meanMotionPerFrame(seq.data(), 2, 3, 6);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m[0], (1.0 + (0 + 5) / 2.0) / 2);  // (sample 0: 1, sample 1: 2.5) / 2
  EXPECT_DOUBLE_EQ(m[1], (1.0 + 0.0) / 2);
  EXPECT_TRUE(meanMotionPerFrame(seq.data(), 2, 1, 6).empty());
}

TEST(MotionRealism, CumulativeMotionDistanceWeighsEarlyFramesMost) {
  // T = 4 frames (3 steps): weights 3, 2, 1.
  EXPECT_DOUBLE_EQ(cumulativeMotionDistance({0.5, 0.5, 0.5}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(cumulativeMotionDistance({0.0, 0.5, 0.5}, 0.5), 3 * 0.5);
  EXPECT_DOUBLE_EQ(cumulativeMotionDistance({0.5, 0.5, 0.0}, 0.5), 1 * 0.5);
  EXPECT_DOUBLE_EQ(cumulativeMotionDistance({1.0, 0.0, 0.25}, 0.5), 3 * 0.5 + 2 * 0.5 + 0.25);
  EXPECT_DOUBLE_EQ(meanOf({1.0, 2.0, 6.0}), 3.0);
  EXPECT_DOUBLE_EQ(meanOf({}), 0.0);
}

TEST(MotionRealism, AveragePairwiseDistanceOfFutures) {
  // T = 1, D = 2: points (0, 0), (3, 4), (6, 8): distances 5, 10, 5 -> mean 20 / 3.
  const float a[] = {0, 0}, b[] = {3, 4}, c[] = {6, 8};
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({a, b, c}, 1, 2), 20.0 / 3);
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({a}, 1, 2), 0.0);
  // T = 2 flattens the frames: (0, 0, 0, 0) vs (3, 4, 0, 0) = 5.
  const float d[] = {0, 0, 0, 0}, e[] = {3, 4, 0, 0};
  EXPECT_DOUBLE_EQ(averagePairwiseDistance({d, e}, 2, 2), 5.0);
}

TEST(MotionCategory, NamesOfTheMocapSources) {
  EXPECT_EQ(motionCategory("accad/Male2/Male2_B3_Walk.bvh.gz"), "walk");
  EXPECT_EQ(motionCategory("Male2_C4_RunToWalk.bvh.gz"), "run");
  EXPECT_EQ(motionCategory("Male2_C6_StandToRunBackwards.bvh.gz"), "run");
  EXPECT_EQ(motionCategory("Male2_A6_BoxLift.bvh.gz"), "pick up");
  EXPECT_EQ(motionCategory("Male2_B24_WalkToCrouch.bvh.gz"), "walk");
  EXPECT_EQ(motionCategory("Male2_E1_JabLeft.bvh.gz"), "strike");
  EXPECT_EQ(motionCategory("Female1_Boxing.bvh"), "strike");  // boxing is no box to pick up
  EXPECT_EQ(motionCategory("Male2_A11_CrawlForward.bvh.gz"), "ground");
  EXPECT_EQ(motionCategory("Male2_B17_WalkToHopToWalk.bvh.gz"), "walk");
  EXPECT_EQ(motionCategory("Male2_A15_SkipToStand.bvh.gz"), "jump");
  EXPECT_EQ(motionCategory("Male2_D8_BowToReady.bvh.gz"), "other");
  // Words start at capitals or after non-letters: "Transition" holds no "sit", "Prune" no run.
  EXPECT_EQ(motionCategory("Transition_Prune.bvh"), "other");
  EXPECT_EQ(motionCategory("HDM_bd_sitDownChair_001_120.amc"), "ground");
  // A numbered file takes its folder's category.
  EXPECT_EQ(motionCategory("cmu_li2018/test/jumping/jumping_1.bvh.gz"), "jump");
  EXPECT_EQ(motionCategory("cmu/walking/07_01.bvh"), "walk");
  EXPECT_EQ(motionCategory("cmu/07/07_01.bvh"), "other");
  EXPECT_EQ(motionCategories().size(), 7u);
  EXPECT_EQ(motionCategories().back(), "other");
}

}  // namespace
}  // namespace mojo::engine
