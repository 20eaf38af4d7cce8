#include "engine/motion/frame_rate_table.h"

#include <gtest/gtest.h>

#include "engine/motion/clip_loader.h"
#include "tests/engine/motion/test_clips.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TEST(FrameRateTable, ManifestInAnAncestorFolder) {
  test::TempDir dir;
  test::writeFile(dir.file("set/MANIFEST.csv"),
                  "file,frames,fps_header,fps_true\nsalsa/01.bvh,4,120.0,60\n");
  test::writeFile(dir.file("set/salsa/01.bvh.gz"), test::gzipBytes(test::smallBvh()));
  auto rate = findTrueFrameRate(dir.file("set/salsa/01.bvh.gz"));
  ASSERT_TRUE(rate.has_value());
  EXPECT_EQ(rate->fps, 60.0);
  auto loaded = loadClip(dir.file("set/salsa/01.bvh.gz"));
  ASSERT_TRUE(loaded.ok()) << loaded.error().message();
  EXPECT_EQ(loaded->clip.fps, 60.0);
  EXPECT_EQ(loaded->clip.source.header_fps, 120.0);
  ASSERT_EQ(loaded->notes.size(), 1u);
  EXPECT_NE(loaded->notes[0].find("MANIFEST.csv"), std::string::npos);
}

TEST(FrameRateTable, CmuIndexBySubjectAndTrial) {
  test::TempDir dir;
  test::writeFile(dir.file("cmu_index/cmu_trials_index.csv"),
                  "\"Subject\",\"Trial #\",\"Motion Description\",\"framerate\"\n60,1,\"salsa, "
                  "step\",60\n1,1,walk,120\n");
  test::writeFile(dir.file("clips/60/60_01.bvh"), test::smallBvh());
  test::writeFile(dir.file("clips/60/unrelated.bvh"), test::smallBvh());
  auto rate = findTrueFrameRate(dir.file("clips/60/60_01.bvh"));
  ASSERT_TRUE(rate.has_value());
  EXPECT_EQ(rate->fps, 60.0);
  EXPECT_FALSE(findTrueFrameRate(dir.file("clips/60/unrelated.bvh")).has_value());
  ClipLoadOptions given;
  given.read.fps = 30;
  EXPECT_EQ(loadClip(dir.file("clips/60/60_01.bvh"), given)->clip.fps, 30.0);
  ClipLoadOptions off;
  off.read.look_up_true_fps = false;
  EXPECT_EQ(loadClip(dir.file("clips/60/60_01.bvh"), off)->clip.fps, 120.0);
}

TEST(ClipLoader, UnknownFormatAndBadOptions) {
  auto a = loadClip("clip.fbx");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message().find("unknown motion format 'fbx'"), std::string::npos);
  ClipLoadOptions bad;
  bad.read.fps = -1;
  EXPECT_FALSE(loadClip("x.bvh", bad).ok());
  bad.read.fps = 0;
  bad.read.units = "parsec";
  EXPECT_FALSE(loadClip("x.bvh", bad).ok());
}

}  // namespace
}  // namespace mojo::engine
