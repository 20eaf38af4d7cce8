#include "app/studio/studio_settings.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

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

TEST(StudioSettings, EachSettingIsDeclaredOnceInTheTable) {
  // A boolean's explicit value may end the arguments.
  StudioSettings s;
  ASSERT_TRUE(applySettingsFlags({"--markers", "on", "--ortho", "off"}, &s, nullptr).ok());
  EXPECT_TRUE(s.show_markers);
  EXPECT_FALSE(s.camera.orthographic);
  // The file keeps strings as strings, numbers as numbers, and reads "7" as 7.
  s.clip = "123";
  const auto j = nlohmann::json::parse(settingsToJson(s));
  EXPECT_TRUE(j["clip"].is_string());
  EXPECT_TRUE(j["samples"].is_number_integer());
  EXPECT_EQ(j["layout"], "overlay");
  EXPECT_EQ(j["camera-target"], "0.0,0.8999999761581421,0.0");
  StudioSettings back;
  ASSERT_TRUE(
      applySettingsJson(R"({"samples": "7", "markers": "on", "loop": "range"})", &back).ok());
  EXPECT_EQ(back.samples, 7);
  EXPECT_TRUE(back.show_markers);
  EXPECT_EQ(back.loop, LoopMode::kRange);
  auto e = applySettingsJson(R"({"samples": "ten"})", &back, "s.json");
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().message(), "s.json: samples: expected a whole number, got \"ten\"");
  // Every key is its flag; the ranges are the table's, and validate() checks them.
  for (const auto& f : settingsFields().fields()) EXPECT_EQ(f.flag, f.key);
  StudioSettings v;
  v.ghost_count = 21;
  EXPECT_EQ(v.validate().error().message(), "ghost-count: expected 0 to 20, got 21");
  EXPECT_NE(settingsFlagsHelp().find("--loop off|all|range            loop mode [all]"),
            std::string::npos);
}

}  // namespace
}  // namespace mojo::app
