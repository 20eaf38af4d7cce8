#include "engine/motion/dataset_split.h"

#include <gtest/gtest.h>

#include "engine/motion/clip_discovery.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

TEST(DatasetSplit, DefaultRulesFollowTheSharedReadme) {
  const SplitRules r = SplitRules::sharedMocapDefault();
  ASSERT_TRUE(r.validate().ok());
  auto split = [&](const std::string& p) { return r.classify(p).split; };
  EXPECT_EQ(split("/d/mocap/cmu_mb/01/01_01.bvh.gz"), "train");
  EXPECT_EQ(split("/d/mocap/cmu_mb/03/03_02.bvh.gz"), "validation");
  EXPECT_EQ(split("/d/mocap/cmu_mb/08/08_01.bvh.gz"), "validation");
  EXPECT_EQ(split("/d/mocap/cmu_daz/13/13_29.bvh.gz"), "train");
  EXPECT_EQ(split("/d/mocap/cmu_daz/03/03_01.bvh.gz"), "");
  EXPECT_NE(r.classify("/d/mocap/cmu_daz/08/08_01.bvh.gz").reason.find("cmu_mb"),
            std::string::npos);
  EXPECT_EQ(split("/d/mocap/cmu_daz_dance/salsa/03.bvh.gz"), "train");
  EXPECT_EQ(split("/d/mocap/cmu_li2018/test/walking/walking_1.bvh.gz"), "validation");
  EXPECT_EQ(split("/d/mocap/cmu_li2018/train/walking/walking_3.bvh.gz"), "train");
  EXPECT_EQ(split("/d/mocap/hdm05_amc/test/1/HDM_mm_depositFloorR_019_120.amc.gz"), "validation");
  EXPECT_EQ(split("/d/mocap/hdm05_bvh/tr/HDM_tr_grabHighR_023_120.bvh.gz"), "validation");
  EXPECT_EQ(split("/d/mocap/hdm05_bvh/dg/HDM_dg_grabHighR_013_120.bvh.gz"), "train");
  EXPECT_EQ(split("/d/mocap/accad/Male2/Walking/B9_-_Walk_turn_left_90.bvh.gz"), "test");
  EXPECT_EQ(split("/d/mocap/accad/Female1/General/A1_-_Stand.bvh.gz"), "test");
  EXPECT_EQ(split("/home/me/my_clip.bvh"), "train");  // unmatched -> train
}

TEST(DatasetSplit, TakeIdentities) {
  EXPECT_EQ(takeIdentity("/x/cmu_mb/02/02_01.bvh.gz"), "cmu:2_1");
  EXPECT_EQ(takeIdentity("/y/cmu_daz/02/02_01.bvh"), "cmu:2_1");
  EXPECT_EQ(takeIdentity("/z/hdm05_amc/train/1/HDM_bd_depositFloorR_001_120.amc.gz"),
            takeIdentity("/z/hdm05_bvh/bd/HDM_bd_depositFloorR_001_120.bvh.gz"));
  EXPECT_EQ(takeIdentity("/z/salsa/03.bvh.gz"), "");
}

TEST(DatasetSplit, RulesFromJsonAndTheirErrors) {
  test::TempDir dir;
  test::writeFile(dir.file("r.json"),
                  R"({"rules": [{"pattern": "*/a/*", "split": "test"},
                                {"pattern": "*/b/*", "split": "", "reason": "bad takes"}],
                      "unmatched": ""})");
  auto r = SplitRules::load(dir.file("r.json"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->classify("/q/a/1.bvh").split, "test");
  EXPECT_EQ(r->classify("/q/b/1.bvh").reason, "bad takes");
  EXPECT_EQ(r->classify("/q/c/1.bvh").split, "");
  test::writeFile(dir.file("bad.json"), R"({"rules": [{"pattern": "*", "split": "holdout"}]})");
  auto bad = SplitRules::load(dir.file("bad.json"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message().find("holdout"), std::string::npos);
  test::writeFile(dir.file("bad2.json"), R"({"rules": 3})");
  EXPECT_FALSE(SplitRules::load(dir.file("bad2.json")).ok());
}

TEST(ClipDiscovery, FoldersGlobsAndManifests) {
  test::TempDir dir;
  test::writeFile(dir.file("set/a/01_01.bvh.gz"), "x");
  test::writeFile(dir.file("set/a/01_02.bvh"), "x");
  test::writeFile(dir.file("set/b/take.amc"), "x");
  test::writeFile(dir.file("set/b/notes.txt"), "x");
  test::writeFile(dir.file("set/MANIFEST.csv"),
                  "file,subject,duplicate_of\na/01_01.bvh,1,\na/01_02.bvh,1,02_01\n");
  auto all = discoverClips({dir.file("set")});
  ASSERT_TRUE(all.ok()) << all.error().message();
  ASSERT_EQ(all->size(), 3u);
  EXPECT_NE((*all)[0].path.find("01_01.bvh.gz"), std::string::npos);
  EXPECT_EQ((*all)[0].manifest.at("subject"), "1");
  EXPECT_EQ((*all)[1].manifest.at("duplicate_of"), "02_01");
  EXPECT_TRUE((*all)[2].manifest.empty());
  auto listed = discoverClips({dir.file("set/MANIFEST.csv")});
  ASSERT_TRUE(listed.ok()) << listed.error().message();
  EXPECT_EQ(listed->size(), 2u);
  auto globbed = discoverClips({dir.file("set/*/01_*"), dir.file("set/a/01_02.bvh")});
  ASSERT_TRUE(globbed.ok());
  EXPECT_EQ(globbed->size(), 2u);  // repeats removed
  EXPECT_FALSE(discoverClips({dir.file("set/b/notes.txt")}).ok());
  EXPECT_FALSE(discoverClips({dir.file("nothing_here")}).ok());
  EXPECT_FALSE(discoverClips({dir.file("set/*.xyz")}).ok());
  test::writeFile(dir.file("set2/MANIFEST.csv"), "file\nmissing.bvh\n");
  auto missing = discoverClips({dir.file("set2/MANIFEST.csv")});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message().find(":2:"), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
