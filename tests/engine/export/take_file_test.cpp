#include "engine/export/take_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/io/npz.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

// A take of T frames with 2 markers and 2 body joints, values made from their indices.
Take smallTake(int T = 12, int source = 5) {
  Take t;
  t.fps = 15;
  t.body_model_hash = "abc";
  t.layout = "TWO";
  t.marker_names = {"LHEE", "RHEE"};
  for (int f = 0; f < T; ++f) {
    for (int v = 0; v < kBodyJointValues; ++v) t.joints.push_back(0.01f * f + 0.001f * v);
    for (int v = 0; v < 6; ++v) t.markers.push_back(0.02f * f - 0.003f * v);
    for (int v = 0; v < 6; ++v) t.poses.push_back(0.1f * std::sin(0.3f * f + v));
    t.trans.insert(t.trans.end(), {0.05f * f, 0.9f, -0.01f * f});
  }
  t.betas = {0.5, -1.25, 2.0};
  t.source_frames = source;
  t.seams = {source, source + 3};
  t.meta_json = R"({"clip": "walk.bvh", "steps": [{"sample": 2}, {"sample": 7}]})";
  return t;
}

TEST(TakeFile, RoundTripKeepsEveryArrayAndTheRecord) {
  test::TempDir dir;
  const Take t = smallTake();
  ASSERT_TRUE(writeTake(t, dir.file("t.npz")).ok());
  auto r = readTake(dir.file("t.npz"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->frames(), 12);
  EXPECT_EQ(r->numBodyJoints(), 2);
  EXPECT_EQ(r->joints, t.joints);
  EXPECT_EQ(r->markers, t.markers);
  EXPECT_EQ(r->poses, t.poses);
  EXPECT_EQ(r->trans, t.trans);
  EXPECT_EQ(r->betas, t.betas);
  EXPECT_EQ(r->seams, t.seams);
  EXPECT_EQ(r->source_frames, 5);
  EXPECT_EQ(r->marker_names, t.marker_names);
  EXPECT_EQ(r->body_model_hash, "abc");
  EXPECT_EQ(r->layout, "TWO");
  const auto meta = nlohmann::json::parse(r->meta_json);
  EXPECT_EQ(meta["format"], "mojo-take");
  EXPECT_EQ(meta["clip"], "walk.bvh");
  EXPECT_EQ(meta["steps"][1]["sample"], 7);
  EXPECT_EQ(meta["frames"], 12);
  // bodyAt: frame 4's axis-angles, translation and the one shape.
  const BodyPose p = r->bodyAt(4);
  ASSERT_EQ(p.axis_angles.size(), 6u);
  EXPECT_NEAR(p.axis_angles[5], 0.1 * std::sin(0.3 * 4 + 5), 1e-6);
  EXPECT_NEAR(p.translation.x(), 0.2, 1e-6);
  EXPECT_EQ(p.betas, t.betas);
}

TEST(TakeFile, TruncateDropsTheFramesAndSeamsAfter) {
  Take t = smallTake();
  t.truncate(8);
  EXPECT_EQ(t.frames(), 8);
  EXPECT_EQ(t.joints.size(), 8u * kBodyJointValues);
  EXPECT_EQ(t.seams, (std::vector<int>{5}));
  EXPECT_TRUE(t.validate().ok());
  t.truncate(3);  // inside the source: the source ends there, no seam left
  EXPECT_EQ(t.source_frames, 3);
  EXPECT_TRUE(t.seams.empty());
}

TEST(TakeFile, BadTakesAreRefusedWithTheMember) {
  test::TempDir dir;
  auto refused = [&](Take t, const std::string& words) {
    const NpzFile npz = takeNpz(t);
    auto r = takeFromNpz(npz, "bad.npz");
    ASSERT_FALSE(r.ok()) << words;
    EXPECT_NE(r.error().message().find(words), std::string::npos) << r.error().message();
  };
  Take nan = smallTake();
  nan.markers[7] = std::nanf("");
  refused(nan, "markers holds a non-finite");
  Take seams = smallTake();
  seams.seams = {6, 5};
  refused(seams, "seams must ascend");
  Take late = smallTake();
  late.seams = {5, 12};
  refused(late, "seams must ascend");
  Take source = smallTake();
  source.source_frames = 0;
  source.seams.clear();
  refused(source, "source_frames");
  Take unseamed = smallTake();  // frames after the clip's but no seam
  unseamed.seams.clear();
  refused(unseamed, "seams must start at source_frames");
  // Shapes that disagree: joints of another frame count.
  Take t = smallTake();
  NpzFile npz = takeNpz(t);
  npz.set("joints", makeNpyArray(std::vector<float>(11 * kBodyJointValues, 0.f), {11, 22, 3}));
  auto r = takeFromNpz(npz, "bad.npz");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("bad.npz: joints has shape (11, 22, 3), expected (12, 22, 3)"),
            std::string::npos)
      << r.error().message();
  // Another kind of file.
  NpzFile other = takeNpz(t);
  other.set("meta", makeNpyString(R"({"format": "mojo-prediction", "version": 1})"));
  r = takeFromNpz(other, "pred.npz");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("expected \"mojo-take\""), std::string::npos);
  // A missing member.
  NpzFile missing;
  missing.set("meta", makeNpyString(R"({"format": "mojo-take", "version": 1, "fps": 15})"));
  r = takeFromNpz(missing, "m.npz");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("no member 'trans'"), std::string::npos);
}

TEST(TakeFile, ATruncatedFileIsRefusedAndAnExistingOneKept) {
  test::TempDir dir;
  const std::string path = dir.file("t.npz");
  ASSERT_TRUE(writeTake(smallTake(), path).ok());
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  test::writeFile(dir.file("cut.npz"), bytes.substr(0, bytes.size() / 2));
  auto r = readTake(dir.file("cut.npz"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("cut.npz"), std::string::npos) << r.error().message();
  // An invalid take is not written: the file on disk stays the good one.
  Take bad = smallTake();
  bad.trans.pop_back();
  EXPECT_FALSE(writeTake(bad, path).ok());
  EXPECT_TRUE(readTake(path).ok());
}

// The fuzz corpus's take (numpy's np.savez, tests/fuzz/corpus/prediction/take_small.npz) reads:
// the fuzzer starts from a valid take, and another writer's files are read.
TEST(TakeFile, TheFuzzCorpusTakeReads) {
  auto t = readTake(std::string(MOJO_SOURCE_DIR) + "/tests/fuzz/corpus/prediction/take_small.npz");
  ASSERT_TRUE(t.ok()) << t.error().message();
  EXPECT_EQ(t->frames(), 8);
  EXPECT_EQ(t->source_frames, 4);
  EXPECT_EQ(t->seams, (std::vector<int>{4, 6}));
  EXPECT_EQ(t->numBodyJoints(), 2);
}

}  // namespace
}  // namespace mojo::engine
