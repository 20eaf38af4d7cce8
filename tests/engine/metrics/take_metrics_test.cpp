#include "engine/metrics/take_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mojo::engine {
namespace {

// A stick body (Y up): the pelvis (joint 0) at `x` along X, the ankles (7, 8) on the floor, the
// head (15) `head` metres above them; markers LHEE and RHEE at the ankles, one at the head.
void addFrame(Take* t, double x, double head, double heel_y = 0.02) {
  std::vector<float> j(kBodyJointValues, 0.f);
  j[0] = float(x), j[1] = 0.9f;
  j[7 * 3] = float(x) - 0.1f, j[8 * 3] = float(x) + 0.1f;
  j[15 * 3] = float(x), j[15 * 3 + 1] = float(head);
  t->joints.insert(t->joints.end(), j.begin(), j.end());
  t->markers.insert(t->markers.end(), {float(x) - 0.1f, float(heel_y), 0.f, float(x) + 0.1f,
                                       float(heel_y), 0.f, float(x), float(head) + 0.1f, 0.f});
  t->poses.insert(t->poses.end(), 6, 0.f);
  t->trans.insert(t->trans.end(), {float(x), 0.f, 0.f});
}

Take emptyTake() {
  Take t;
  t.fps = 10;
  t.marker_names = {"LHEE", "RHEE", "HEAD"};
  return t;
}

// 10 source frames standing, then 40 frames walking at 1 m/s (0.1 m a frame at 10 fps) with the
// head at full height, in two kept futures of 20; the second crouches (head at 1.0 of a 1.6 m
// source: below 0.8 x 1.6).
TEST(TakeMetrics, SegmentsCountWhatHappensInThem) {
  Take t = emptyTake();
  for (int f = 0; f < 10; ++f) addFrame(&t, 0.0, 1.6);
  for (int f = 0; f < 40; ++f) addFrame(&t, 0.1 * (f + 1), f >= 20 ? 1.0 : 1.6);
  t.source_frames = 10;
  t.seams = {10, 30};
  TakeMetricsOptions o;
  o.segment_seconds = 2;  // 20 frames
  auto s = takeStats(t, o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_NEAR(s->source_head_height, 1.6, 1e-6);
  ASSERT_EQ(s->segments.size(), 2u);
  EXPECT_EQ(s->segments[0].first, 10);
  EXPECT_EQ(s->segments[0].frames, 20);
  EXPECT_NEAR(s->segments[0].travel, 20 * 0.1, 1e-5);  // from frame 9 to 29
  EXPECT_DOUBLE_EQ(s->segments[0].upright, 1.0);
  EXPECT_DOUBLE_EQ(s->segments[1].upright, 0.0);
  EXPECT_DOUBLE_EQ(s->segments[0].still, 0.0);
  // Both heels 2 cm up and sliding 10 cm a frame: every frame skates.
  EXPECT_DOUBLE_EQ(s->segments[0].skating, 1.0);
  EXPECT_DOUBLE_EQ(s->segments[0].ground_penetration, 0.0);
  EXPECT_NEAR(s->continuation.travel, 4.0, 1e-5);
  EXPECT_DOUBLE_EQ(s->continuation.upright, 0.5);
  // The seams: at frame 10 every marker steps 0.1 (as inside); at frame 30 the head marker
  // drops 0.6 m besides moving 0.1 along X.
  ASSERT_EQ(s->seam_steps.size(), 2u);
  EXPECT_NEAR(s->seam_steps[0], 0.1, 1e-6);
  EXPECT_NEAR(s->seam_steps[1], std::hypot(0.1, 0.6), 1e-6);
  EXPECT_NEAR(s->inside_step_p99, 0.1, 1e-6);
  EXPECT_NEAR(s->inside_accel_p99, 0.0, 1e-6);
  EXPECT_NEAR(s->seam_accels[0], 0.1, 1e-6);  // from standing (0 a frame) to 0.1 a frame
}

TEST(TakeMetrics, StandingStillAndBelowTheFloor) {
  Take t = emptyTake();
  for (int f = 0; f < 30; ++f) addFrame(&t, 0.0, 1.6, f < 10 ? 0.02 : -0.03);
  t.source_frames = 10;
  t.seams = {10};
  auto s = takeStats(t);
  ASSERT_TRUE(s.ok());
  ASSERT_EQ(s->segments.size(), 1u);                    // 20 frames in 5 s segments at 10 fps
  EXPECT_DOUBLE_EQ(s->segments[0].still, 19.0 / 20.0);  // the first frame steps 5 cm down
  EXPECT_NEAR(s->segments[0].ground_penetration, 0.03, 1e-6);
  EXPECT_DOUBLE_EQ(s->segments[0].skating, 0.0);
  ASSERT_EQ(s->seam_steps.size(), 1u);
  EXPECT_NEAR(s->seam_steps[0], 0.05, 1e-6);  // the heels step 5 cm down at the seam
}

TEST(TakeMetrics, InvalidTakesAndOptionsAreRefused) {
  Take t = emptyTake();
  EXPECT_FALSE(takeStats(t).ok());  // no frame
  for (int f = 0; f < 5; ++f) addFrame(&t, 0.0, 1.6);
  t.source_frames = 5;
  TakeMetricsOptions o;
  o.segment_seconds = 0;
  EXPECT_FALSE(takeStats(t, o).ok());
  EXPECT_TRUE(takeStats(t).ok());
}

}  // namespace
}  // namespace mojo::engine
