// datasetCategories / skippedByReason on a dataset's metadata made here (no windows needed).
#include "engine/metrics/dataset_categories.h"

#include <gtest/gtest.h>

#include "engine/metrics/motion_category.h"

namespace {

using mojo::engine::DatasetClip;
using mojo::engine::MotionDataset;

DatasetClip clip(const std::string& path, const std::string& split, int frames, int windows) {
  DatasetClip c;
  c.path = path, c.split = split, c.frames = frames, c.windows = windows;
  return c;
}

TEST(DatasetCategories, CountsClipsWindowsAndMinutesPerSplitAndCategory) {
  MotionDataset d;
  d.fps = 15;
  d.clips = {clip("accad/Male1/Male1_B10_WalkTurnLeft45.bvh.gz", "test", 900, 3),
             clip("accad/Male1/Male1_A5_PickUpBox.bvh.gz", "test", 450, 1),
             clip("accad/Female1/Female1_B3_Walk1.bvh.gz", "test", 180, 2),
             clip("mocap/walking/07.bvh", "train", 1800, 7),  // the folder's category
             clip("cmu_mb/01/01_01.bvh.gz", "train", 90, 1),  // a number: "other"
             clip("elsewhere/Jog.bvh", "holdout", 900, 5)};   // no such split: not counted
  const auto counts = mojo::engine::datasetCategories(d);
  ASSERT_EQ(counts.size(), 3u);  // train, validation, test
  const auto& categories = mojo::engine::motionCategories();
  for (const auto& split : counts) {
    ASSERT_EQ(split.size(), categories.size());
    for (std::size_t c = 0; c < categories.size(); ++c) EXPECT_EQ(split[c].category, categories[c]);
  }
  auto find = [&](int split, const std::string& category) {
    for (const auto& c : counts[split])
      if (c.category == category) return c;
    ADD_FAILURE() << category;
    return mojo::engine::DatasetCategoryCount{};
  };
  const auto test_walk = find(2, "walk");
  EXPECT_EQ(test_walk.clips, 2);
  EXPECT_EQ(test_walk.windows, 5);
  EXPECT_DOUBLE_EQ(test_walk.minutes, (900 + 180) / 15.0 / 60.0);  // 1.2 min
  EXPECT_EQ(find(2, "pick up").clips, 1);
  EXPECT_EQ(find(2, "pick up").windows, 1);
  EXPECT_DOUBLE_EQ(find(2, "pick up").minutes, 0.5);
  EXPECT_EQ(find(0, "walk").clips, 1);
  EXPECT_EQ(find(0, "walk").windows, 7);
  EXPECT_DOUBLE_EQ(find(0, "walk").minutes, 2.0);
  EXPECT_EQ(find(0, "other").clips, 1);
  EXPECT_EQ(find(0, "pick up").clips, 0);
  int runs = 0, validation_clips = 0;  // the holdout jog is in no split
  for (const auto& split : counts) runs += split[0].clips;
  for (const auto& c : counts[1]) validation_clips += c.clips;
  EXPECT_EQ(categories[0], "run");
  EXPECT_EQ(runs, 0);
  EXPECT_EQ(validation_clips, 0);
}

TEST(DatasetCategories, SkippedClipsByTheKindOfTheirReason) {
  MotionDataset d;
  d.clips = {clip("kept.bvh", "train", 900, 3)};
  d.skipped = {{"a.bvh", "too short: 46 frames at 15 fps (3.00 s); a window needs 60"},
               {"b.bvh", "duplicate: the same take as c.amc"},
               {"kept.bvh", "glitches: 2 window(s) dropped (a marker jump above 0.3 m per frame)"},
               {"d.bvh", "too short: 18 frames at 15 fps (1.17 s); a window needs 60"},
               {"g.bvh", "glitches: every window has a marker jump above 0.3 m per frame"},
               {"e.bvh", "unreadable"}};
  const auto kinds = mojo::engine::skippedByReason(d);
  ASSERT_EQ(kinds.size(), 5u);
  EXPECT_EQ(kinds[0], std::make_pair(std::string("too short"), 2));
  EXPECT_EQ(kinds[1], std::make_pair(std::string("duplicate"), 1));
  // A kept clip that lost windows is not a left-out clip, whatever its reason says.
  EXPECT_EQ(kinds[2], std::make_pair(std::string(mojo::engine::kKeptClipKind), 1));
  EXPECT_EQ(kinds[3], std::make_pair(std::string("glitches"), 1));
  EXPECT_EQ(kinds[4], std::make_pair(std::string("unreadable"), 1));
  EXPECT_TRUE(mojo::engine::skippedByReason(MotionDataset{}).empty());
}

}  // namespace
