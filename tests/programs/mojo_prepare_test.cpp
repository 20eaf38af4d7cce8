// `mojo prepare` and `mojo prior` as a user runs them: the demo clip to a dataset, the prior
// learned from it, bad options, and Ctrl-C leaving nothing behind.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "engine/fit/pose_prior.h"
#include "engine/motion/motion_dataset.h"
#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {

using mojo::test::run;
const std::string kDemo = mojo::test::demoClipPath();

TEST(MojoPrepare, DemoClipToDatasetAndPrior) {
  mojo::test::TempDir dir;
  auto r = run("prepare " + kDemo + " --mirror --out " + dir.file("demo.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("windows"), std::string::npos);
  auto d = mojo::engine::readMotionDataset(dir.file("demo.npz"));
  ASSERT_TRUE(d.ok()) << d.error().message();
  EXPECT_EQ(d->clips.size(), 1u);
  EXPECT_EQ(d->numWindows(), 2 * d->clips[0].windows);
  EXPECT_GE(d->clips[0].windows, 1);
  EXPECT_EQ(d->layouts.size(), 2u);
  EXPECT_NE(d->created_by.find("--mirror"), std::string::npos);
  // mojo info describes the dataset (not "not an AMASS file"): its windows and body hash.
  auto info = run("info " + dir.file("demo.npz"));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("MOJO dataset"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find(d->body_model_hash), std::string::npos) << info.output;
  const std::string windows = std::to_string(d->numWindows()) + " windows (" +
                              std::to_string(d->clips[0].windows) + " mirrored)";
  EXPECT_NE(info.output.find(windows), std::string::npos) << info.output;
  // By motion category (the demo walk is a walk): clips / unmirrored windows / minutes.
  char walk[64];
  std::snprintf(walk, sizeof(walk), "walk 1 / %d / %.1f", d->clips[0].windows,
                d->clips[0].frames / d->fps / 60.0);
  EXPECT_NE(info.output.find(walk), std::string::npos) << info.output;
  auto json_info = run("info --json " + dir.file("demo.npz"));
  ASSERT_EQ(json_info.exit_code, 0) << json_info.output;
  const auto j = nlohmann::json::parse(json_info.output, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << json_info.output;
  int categorised = 0;
  for (const auto& s : j.at("splits"))
    for (const auto& c : s.at("categories")) categorised += c.at("clips").get<int>();
  EXPECT_EQ(categorised, 1);
  std::size_t skipped = 0;
  for (const auto& r : j.at("skipped_by_reason")) skipped += r.at("count").get<std::size_t>();
  EXPECT_EQ(skipped, j.at("skipped").get<std::size_t>());
  auto p = run("prior " + dir.file("demo.npz") + " --out " + dir.file("prior.json"));
  ASSERT_EQ(p.exit_code, 0) << p.output;
  auto prior = mojo::engine::loadPosePrior(dir.file("prior.json"));
  ASSERT_TRUE(prior.ok()) << prior.error().message();
  EXPECT_EQ(prior->numJoints(), d->num_joints);
  EXPECT_EQ(prior->body_model, d->body_model_hash);
  auto empty = run("prior " + dir.file("demo.npz") + " --split test --out " + dir.file("p2.json"));
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_NE(empty.output.find("holds no windows"), std::string::npos);
  EXPECT_EQ(run("prior " + dir.file("demo.npz") + " --split holdout --out " + dir.file("p2.json"))
                .exit_code,
            2);
}

// mojo info counts what prepare left out by reason: a clip too short for one window beside the
// demo walk.
TEST(MojoPrepare, InfoCountsTheLeftOutClipsByReason) {
  mojo::test::TempDir dir;
  // The demo walk cut to its first 60 frames at 60 fps (1 s: too short for a 4 s window).
  std::ifstream in(kDemo);
  std::string text, line;
  int frames_kept = -1;
  while (std::getline(in, line)) {
    if (line.rfind("Frames:", 0) == 0) line = "Frames: 60";
    if (frames_kept >= 0 && frames_kept++ >= 60) break;
    if (line.rfind("Frame Time:", 0) == 0) frames_kept = 0;
    text += line + "\n";
  }
  mojo::test::writeFile(dir.file("short.bvh"), text);
  auto r = run("prepare " + kDemo + " " + dir.file("short.bvh") + " --out " + dir.file("d.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto d = mojo::engine::readMotionDataset(dir.file("d.npz"));
  ASSERT_TRUE(d.ok()) << d.error().message();
  ASSERT_EQ(d->skipped.size(), 1u);
  EXPECT_EQ(d->skipped[0].second.rfind("too short:", 0), 0u) << d->skipped[0].second;
  auto info = run("info " + dir.file("d.npz"));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("1 entries (listed in the file's metadata): too short 1"),
            std::string::npos)
      << info.output;
}

TEST(MojoPrepare, BadInputAndOptions) {
  mojo::test::TempDir dir;
  EXPECT_EQ(run("prepare " + kDemo).exit_code, 2);  // no --out
  EXPECT_EQ(run("prepare " + kDemo + " --out x.npz --fps 0").exit_code, 2);
  EXPECT_EQ(run("prepare " + kDemo + " --out x.npz --past 2.5").exit_code, 2);
  EXPECT_EQ(run("prepare " + kDemo + " --out x.npz --layouts NOPE").exit_code, 2);
  EXPECT_EQ(run("prepare " + kDemo + " --out x.npz --ground sky").exit_code, 2);
  auto copies = run("prepare " + kDemo + " --out x.npz --shape-copies 17");
  EXPECT_EQ(copies.exit_code, 2);
  EXPECT_NE(copies.output.find("shape_copies must be 0 to 16"), std::string::npos) << copies.output;
  EXPECT_EQ(run("prepare " + kDemo + " --out x.npz --shape-copies 2 --no-sequences").exit_code, 2);
  auto missing = run("prepare " + dir.file("none.bvh") + " --out " + dir.file("x.npz"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("none.bvh"), std::string::npos);
  // Only a clip too short for one window: an error, and no file.
  mojo::test::writeFile(dir.file("short.bvh"),
                        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition "
                        "Zposition Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 10 0\n "
                        "}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0 0 0 0\n0 0 0 0 0 0\n");
  auto none = run("prepare " + dir.file("short.bvh") + " --out " + dir.file("x.npz"));
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("nothing written"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.npz")));
  // An existing file is replaced only by a complete dataset.
  mojo::test::writeFile(dir.file("keep.npz"), "precious");
  run("prepare " + dir.file("short.bvh") + " --out " + dir.file("keep.npz"));
  std::ifstream in(dir.file("keep.npz"));
  std::string kept((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(kept, "precious");
}

TEST(MojoPrepare, InterruptWritesNothing) {
  mojo::test::TempDir dir;
  std::filesystem::create_directories(dir.file("clips"));
  for (int i = 0; i < 30; ++i)
    std::filesystem::copy_file(kDemo, dir.file("clips/c" + std::to_string(i) + ".bvh"));
  const std::string out = dir.file("out.npz");
  int pipe_fd[2];
  ASSERT_EQ(pipe(pipe_fd), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string clips = dir.file("clips");
    const int null_fd = open("/dev/null", O_WRONLY);
    dup2(pipe_fd[1], 1);
    dup2(null_fd, 2);
    close(pipe_fd[0]);
    execl(MOJO_BINARY, MOJO_BINARY, "prepare", clips.c_str(), "--threads", "1", "--out",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipe_fd[1]);
  // The first line is printed once the handler is installed and the work begins.
  std::string seen;
  char c;
  while (seen.find("clip(s)") == std::string::npos && read(pipe_fd[0], &c, 1) == 1) seen += c;
  ASSERT_NE(seen.find("clip(s)"), std::string::npos) << seen;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  while (read(pipe_fd[0], &c, 1) == 1) {
  }
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find("out.npz"), std::string::npos) << e.path();
}

}  // namespace
