// Takes on the real programs: `mojo continue` chains futures from a clip's end (and from a take),
// reproducibly, without pops at the seams; `mojo export` writes the whole take, whose BVH root
// path is the take's pelvis computed a second way; the Studio keeps futures headless into a take
// file and reopens it; bad input is refused with the file or option named.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/export/take_file.h"
#include "engine/metrics/take_metrics.h"
#include "engine/motion/clip_loader.h"
#include "engine/motion/forward_kinematics.h"
#include "tests/programs/run_program.h"
#include "tests/test_util.h"

namespace mojo {
namespace {

const std::string kDemo = std::string(MOJO_SOURCE_DIR) + "/assets/demo/demo_walk.bvh";

test::Result studio(const std::string& args) {
  return test::runCommand(std::string(MOJO_STUDIO_BINARY) + " " + args);
}

// No seam step above max(2 x the 99th percentile of the steps inside the kept futures, 12 cm).
void expectSmoothSeams(const engine::Take& t) {
  auto s = engine::takeStats(t);
  ASSERT_TRUE(s.ok()) << s.error().message();
  for (double v : s->seam_steps) EXPECT_LE(v, std::max(2 * s->inside_step_p99, 0.12));
  EXPECT_GT(s->continuation.upright, 0.95);
}

TEST(MojoContinue, ChainsFuturesFromTheClipsEndReproducibly) {
  test::TempDir dir;
  const std::string take = dir.file("t.npz");
  auto r = test::run("continue " + kDemo + " --seconds 6 --seed 1 --out " + take);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("seams: largest marker step"), std::string::npos) << r.output;
  auto t = engine::readTake(take);
  ASSERT_TRUE(t.ok()) << t.error().message();
  EXPECT_EQ(t->source_frames, 121);  // the demo walk: 481 frames at 60 fps = 121 at 15
  EXPECT_EQ(t->frames(), 121 + 90);
  EXPECT_EQ(t->seams, (std::vector<int>{121, 166}));
  const auto meta = nlohmann::json::parse(t->meta_json);
  ASSERT_EQ(meta["steps"].size(), 2u);
  EXPECT_EQ(meta["steps"][1]["seed"], 2);
  EXPECT_EQ(meta["steps"][0]["rule"], "steady");
  EXPECT_EQ(meta["from"], 121);
  expectSmoothSeams(*t);
  // The same command, the same take.
  r = test::run("continue " + kDemo + " --seconds 6 --seed 1 --out " + dir.file("again.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto again = engine::readTake(dir.file("again.npz"));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->markers, t->markers);
  // A take continues: its frames stay, 3 s more come after a third seam.
  r = test::run("continue " + take + " --seconds 3 --out " + dir.file("longer.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto longer = engine::readTake(dir.file("longer.npz"));
  ASSERT_TRUE(longer.ok());
  EXPECT_EQ(longer->frames(), t->frames() + 45);
  EXPECT_EQ(longer->seams, (std::vector<int>{121, 166, 211}));
  EXPECT_TRUE(std::equal(t->markers.begin(), t->markers.end(), longer->markers.begin()));
  expectSmoothSeams(*longer);
  // Never over an existing file.
  r = test::run("continue " + kDemo + " --seconds 3 --out " + take);
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

// The goal rule from frame 60: the choice of every step is the future ending nearest the goal, so
// the take ends nearer it than the clip's own frame 60 is.
TEST(MojoContinue, AGoalSteersTheChoices) {
  test::TempDir dir;
  auto start =
      test::run("continue " + kDemo + " --from 60 --seconds 0.1 --out " + dir.file("s.npz"));
  ASSERT_EQ(start.exit_code, 0) << start.output;
  auto s = engine::readTake(dir.file("s.npz"));
  ASSERT_TRUE(s.ok());
  const float* p = s->jointsAt(59);
  const double gx = p[0] + 3.0, gz = p[2] - 2.0;  // 3.6 m away on the floor
  char goal[64];
  std::snprintf(goal, sizeof goal, "%.3f,%.3f", gx, gz);
  auto r = test::run("continue " + kDemo + " --from 60 --seconds 9 --goal " + goal + " --out " +
                     dir.file("g.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("goal ("), std::string::npos) << r.output;
  auto g = engine::readTake(dir.file("g.npz"));
  ASSERT_TRUE(g.ok());
  const auto meta = nlohmann::json::parse(g->meta_json);
  EXPECT_EQ(meta["steps"][0]["rule"], "goal");
  const float* e = g->jointsAt(g->frames() - 1);
  EXPECT_LT(std::hypot(e[0] - gx, e[2] - gz), std::hypot(p[0] - gx, p[2] - gz));
}

// The BVH of a take: as many frames as the take, its root at the take's pelvis (the BVH's root
// channels are J0 + translation: the pelvis joint the take records, computed a second way).
TEST(MojoContinue, TheExportedTakeIsTheWholeTake) {
  test::TempDir dir;
  const std::string take = dir.file("t.npz");
  ASSERT_EQ(test::run("continue " + kDemo + " --seconds 4 --out " + take).exit_code, 0);
  auto t = engine::readTake(take);
  ASSERT_TRUE(t.ok());
  auto r = test::run("export " + take + " --bvh " + dir.file("t.bvh"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto clip = engine::loadClip(dir.file("t.bvh"));
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  ASSERT_EQ(clip->clip.numFrames(), t->frames());
  EXPECT_NEAR(clip->clip.fps, 15.0, 1e-6);
  double worst = 0;
  for (int f = 0; f < t->frames(); f += 7) {
    const auto world = engine::forwardKinematics(clip->clip, f);
    const float* j = t->jointsAt(f);
    worst = std::max(worst, (world[0].position - Eigen::Vector3d(j[0], j[1], j[2])).norm());
  }
  EXPECT_LT(worst, 1e-3);
  r = test::run("export " + take + " --out " + dir.file("t.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("a take of " + std::to_string(t->frames()) + " frames"),
            std::string::npos)
      << r.output;
  EXPECT_GT(std::filesystem::file_size(dir.file("t.glb")), 100000u);
}

TEST(MojoContinue, BadInputIsRefused) {
  test::TempDir dir;
  const std::string out = " --out " + dir.file("x.npz");
  auto r = test::run("continue " + kDemo + " --seconds 3 --goal 5" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--goal: expected two numbers X,Z"), std::string::npos) << r.output;
  r = test::run("continue " + kDemo + " --seconds 0" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--seconds"), std::string::npos) << r.output;
  r = test::run("continue " + kDemo + " --seconds 3 --from 500" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--from: expected end or a frame from 15 to 121"), std::string::npos)
      << r.output;
  r = test::run("continue " + kDemo + " --seconds 3 --pick nearest" + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--pick: expected steady"), std::string::npos) << r.output;
  // A take of another body model, and a truncated take.
  const std::string take = dir.file("t.npz");
  ASSERT_EQ(test::run("continue " + kDemo + " --seconds 1 --out " + take).exit_code, 0);
  auto t = engine::readTake(take);
  ASSERT_TRUE(t.ok());
  t->body_model_hash = "0123456789abcdef";
  ASSERT_TRUE(engine::writeTake(*t, dir.file("other.npz")).ok());
  r = test::run("continue " + dir.file("other.npz") + " --seconds 1" + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("a take of another body model"), std::string::npos) << r.output;
  std::ifstream in(take, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  test::writeFile(dir.file("cut.npz"), bytes.substr(0, bytes.size() / 2));
  r = test::run("export " + dir.file("cut.npz") + " --out " + dir.file("cut.glb"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("cut.npz"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.npz")));
}

// `mojo eval` of takes: the demo clip continued 6 s from 2 s in, reported per 3 s; the take's
// travel is the pelvis path a second way (from results.json's segments against the file's
// numbers); a bad field is named.
TEST(MojoEvalTakes, ReportsEverySegmentOfEveryTake) {
  test::TempDir dir;
  test::writeFile(dir.file("takes.json"),
                  "{\"takes\": {\"clips\": [\"" + kDemo +
                      "\"], \"split\": \"\", \"from_seconds\": 2, \"seconds\": 6, "
                      "\"segment_seconds\": 3}, \"samples\": 3}");
  auto r = test::run("eval " + dir.file("takes.json") + " --out " + dir.file("out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("### All clips (1 takes)"), std::string::npos) << r.output;
  std::ifstream in(dir.file("out/results.json"));
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["clips"].size(), 1u);
  const auto& take = j["clips"][0]["take"];
  ASSERT_EQ(take["segments"].size(), 2u);
  EXPECT_EQ(j["clips"][0]["from"], 30);
  EXPECT_EQ(take["segments"][0]["first"], 30);
  EXPECT_EQ(take["segments"][1]["frames"], 45);
  EXPECT_EQ(take["seam_steps"].size(), 2u);  // seams at 30 and 75
  // The recording goes on for 91 frames after frame 30: both segments are recorded.
  EXPECT_EQ(j["clips"][0]["recording"]["segments"].size(), 3u);  // 45 + 45 + 1 frames
  test::writeFile(dir.file("bad.json"),
                  "{\"takes\": {\"clips\": [\"" + kDemo + "\"], \"secs\": 6}}");
  r = test::run("eval " + dir.file("bad.json") + " --out " + dir.file("bad"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown field \"secs\""), std::string::npos) << r.output;
}

// Keep, headless: sample 2 of the first prediction, then sample 1 of the one from its end; the
// take file reopens in the Studio and grows by one more keep.
TEST(MojoStudioHeadless, KeepsFuturesIntoATakeAndReopensIt) {
  test::TempDir dir;
  const std::string take = dir.file("take.npz");
  auto r = studio("--headless " + kDemo + " --samples 3 --start-frame 60 --keep-samples 2,1 " +
                  "--save-take " + take + " --export " + dir.file("take.bvh") +
                  " --timeout 240 --log " + dir.file("log.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto t = engine::readTake(take);
  ASSERT_TRUE(t.ok()) << t.error().message();
  // The export is the take (Ctrl+E with a take open): every frame of it.
  auto bvh = engine::loadClip(dir.file("take.bvh"));
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  EXPECT_EQ(bvh->clip.numFrames(), t->frames());
  EXPECT_EQ(t->source_frames, 60);
  EXPECT_EQ(t->frames(), 60 + 90);
  EXPECT_EQ(t->seams, (std::vector<int>{60, 105}));
  const auto meta = nlohmann::json::parse(t->meta_json);
  ASSERT_EQ(meta["steps"].size(), 2u);
  EXPECT_EQ(meta["steps"][0]["sample"], 2);
  EXPECT_EQ(meta["steps"][1]["sample"], 1);
  EXPECT_EQ(meta["steps"][0]["rule"], "chosen");
  expectSmoothSeams(*t);
  r = studio("--headless " + take + " --samples 2 --keep-samples 1 --save-take " +
             dir.file("take2.npz") + " --timeout 240");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto t2 = engine::readTake(dir.file("take2.npz"));
  ASSERT_TRUE(t2.ok()) << t2.error().message();
  EXPECT_EQ(t2->frames(), t->frames() + 45);
  EXPECT_EQ(t2->seams, (std::vector<int>{60, 105, 150}));
  EXPECT_TRUE(std::equal(t->markers.begin(), t->markers.end(), t2->markers.begin()));
  // An existing take file is not replaced: exit 1.
  r = studio("--headless " + kDemo + " --samples 2 --keep-samples 1 --save-take " + take +
             " --timeout 240");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the take was not saved"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace mojo
