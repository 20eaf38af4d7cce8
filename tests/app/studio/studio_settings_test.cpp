#include "app/studio/studio_settings.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace mojo::app {
namespace {

TEST(StudioSettings, DefaultsAreValidAndRoundTripThroughJson) {
  StudioSettings s;
  EXPECT_TRUE(s.validate().ok());
  s.samples = 7, s.layout = SampleLayout::kGrid, s.show_markers = true, s.camera.target = {1, 2, 3};
  s.clip = "walk.bvh", s.speed = 0.5f, s.loop = LoopMode::kRange;
  StudioSettings back;
  ASSERT_TRUE(applySettingsJson(settingsToJson(s), &back).ok());
  EXPECT_EQ(settingsToJson(back), settingsToJson(s));
  EXPECT_EQ(back.samples, 7);
  EXPECT_EQ(back.layout, SampleLayout::kGrid);
  EXPECT_FLOAT_EQ(back.camera.target[2], 3.0f);
}

TEST(StudioSettings, FlagsSetEveryKindOfField) {
  StudioSettings s;
  std::vector<std::string> pos;
  ASSERT_TRUE(
      applySettingsFlags({"clip.bvh", "--samples=7", "--markers", "--no-ground", "--projection",
                          "off", "--camera-target", "1,2,3", "--layout", "lineup"},
                         &s, &pos)
          .ok());
  EXPECT_EQ(pos, std::vector<std::string>{"clip.bvh"});
  EXPECT_EQ(s.samples, 7);
  EXPECT_TRUE(s.show_markers);
  EXPECT_FALSE(s.show_ground);
  EXPECT_FALSE(s.projection);
  EXPECT_FLOAT_EQ(s.camera.target[1], 2.0f);
  EXPECT_EQ(s.layout, SampleLayout::kLineUp);
}

TEST(StudioSettings, BadInputNamesTheField) {
  StudioSettings s;
  auto e = applySettingsFlags({"--samples", "many"}, &s, nullptr);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("samples: expected a whole number"), std::string::npos);
  e = applySettingsFlags({"--nope"}, &s, nullptr);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("unknown option --nope"), std::string::npos);
  e = applySettingsFlags({"--samples"}, &s, nullptr);
  EXPECT_FALSE(e.ok());
  e = applySettingsFlags({"--camera-target", "1,2"}, &s, nullptr);
  EXPECT_FALSE(e.ok());
  e = applySettingsJson("{\"samples\": [1]}", &s, "x.json");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("x.json"), std::string::npos);
  EXPECT_FALSE(applySettingsJson("{\"colour\": 1}", &s).ok());
  EXPECT_FALSE(applySettingsJson("[1, 2]", &s).ok());
  StudioSettings v;
  v.samples = 51;
  EXPECT_FALSE(v.validate().ok());
  v = StudioSettings(), v.bands = 46;
  EXPECT_FALSE(v.validate().ok());
  v = StudioSettings(), v.solo = 11;  // more than K = 10
  EXPECT_FALSE(v.validate().ok());
  v = StudioSettings(), v.camera.distance = 0;
  EXPECT_FALSE(v.validate().ok());
  v = StudioSettings(), v.frame = 60;
  EXPECT_FALSE(v.validate().ok());
}

TEST(StudioSettings, FilesAreWrittenAtomicallyAndReadBack) {
  test::TempDir dir;
  StudioSettings s;
  s.seed = 42;
  ASSERT_TRUE(saveSettingsFile(dir.file("s.json"), s).ok());
  auto back = loadSettingsFile(dir.file("s.json"));
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back->seed, 42);
  EXPECT_FALSE(loadSettingsFile(dir.file("missing.json")).ok());
  test::writeFile(dir.file("bad.json"), "{\"samples\": 0}");
  auto bad = loadSettingsFile(dir.file("bad.json"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("bad.json"), std::string::npos);
  EXPECT_NE(settingsFlagsHelp().find("--samples K"), std::string::npos);
}

}  // namespace
}  // namespace mojo::app
