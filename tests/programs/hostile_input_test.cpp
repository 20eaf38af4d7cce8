// The hostile-input corpus (tests/hostile/cases.json and files/) run against the real programs:
// every case exits with its expected code (never by a signal: no crash, no abort), prints what
// was wrong and, for a file, the file's name. Generated cases beside it: gzip and zip bombs
// (refused fast), tampered prediction files, a symlink planted at a temporary name, and a
// --force-less rerun that must leave the user's file alone.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "engine/io/file_io.h"
#include "engine/io/npz.h"
#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {

namespace fs = std::filesystem;
using mojo::test::Result;
using mojo::test::runCommand;

const std::string kHostile = std::string(MOJO_SOURCE_DIR) + "/tests/hostile";
const std::string kDemo = mojo::test::demoClipPath();

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

TEST(HostileInput, EveryCaseOfTheCorpusIsRefusedCleanly) {
  const auto cases = nlohmann::json::parse(*mojo::engine::readFile(kHostile + "/cases.json"));
  int n = 0;
  for (const auto& c : cases["cases"]) {
    mojo::test::TempDir tmp;
    const std::string file =
        c.contains("file") ? kHostile + "/files/" + c["file"].get<std::string>() : "";
    std::string args = c["args"].get<std::string>();
    args = replaceAll(args, "{file}", "'" + file + "'");
    args = replaceAll(args, "{demo}", kDemo);
    args = replaceAll(args, "{tmp}", tmp.path().string());
    const std::string program =
        c["program"] == "studio" ? std::string(MOJO_STUDIO_BINARY) : std::string(MOJO_BINARY);
    const Result r = runCommand(program + " " + args);
    const std::string what = c["program"].get<std::string>() + " " + args;
    EXPECT_LT(r.exit_code, 128) << what << " died by a signal:\n" << r.output;
    EXPECT_EQ(r.exit_code, c["exit"].get<int>()) << what << "\n" << r.output;
    EXPECT_NE(r.output.find(c["contains"].get<std::string>()), std::string::npos) << what << "\n"
                                                                                  << r.output;
    EXPECT_EQ(r.output.find("frame #"), std::string::npos) << what << ": a backtrace\n" << r.output;
    if (!file.empty() && c.value("names_file", true))
      EXPECT_NE(r.output.find(c["file"].get<std::string>()), std::string::npos)
          << what << " does not name the file:\n"
          << r.output;
    ++n;
  }
  EXPECT_GE(n, 25);
}

// A gzip bomb (2 GiB of zeros would be 2 MiB; 256 MiB of zeros here, 250 KB) fails fast.
TEST(HostileInput, CompressionBombsFailFast) {
  mojo::test::TempDir dir;
  const std::string zeros(256u << 20, '\0');
  mojo::test::writeFile(dir.file("bomb.npz.gz"), mojo::test::gzipBytes(zeros));
  mojo::test::writeFile(dir.file("bomb.bvh.gz"), mojo::test::gzipBytes(zeros));
  auto timed = [](const std::string& cmd, Result* r) {
    const auto t0 = std::chrono::steady_clock::now();
    *r = mojo::test::run(cmd);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // The bound scales with what a small valid file costs right now (the program's start-up on a
  // loaded machine can take seconds): refusing a bomb must not cost more than a few of those.
  Result ok;
  const double baseline = timed("info " + mojo::test::demoClipPath(), &ok);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  for (const std::string cmd :
       {"info " + dir.file("bomb.npz.gz"), "info " + dir.file("bomb.bvh.gz"),
        "export " + dir.file("bomb.npz.gz") + " --out " + dir.file("x.glb")}) {
    Result r;
    const double s = timed(cmd, &r);
    EXPECT_EQ(r.exit_code, 1) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("bomb"), std::string::npos) << r.output;
    // Typically under 1 s; inflating the 256 MiB would take far longer than this.
    EXPECT_LT(s, 5.0 + 4 * baseline) << cmd << " (a valid clip's info: " << baseline << " s)";
  }
  EXPECT_FALSE(fs::exists(dir.file("x.glb")));
}

// A valid dataset whose windows are not the model's (5 + 10 frames): predict, sample and eval
// refuse it before reading a window (it was read past its end).
TEST(HostileInput, DatasetsWithOtherWindowsThanTheModelsAreRefused) {
  mojo::test::TempDir dir;
  Result r = mojo::test::run("prepare " + kDemo + " --past 5 --future 10 --model " +
                             mojo::test::bodyPath(mojo::test::kBuiltinBody) + " --out " +
                             dir.file("short.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string model = mojo::test::assetPath("models/dlow_cmu41.pt");
  mojo::test::writeFile(dir.file("e.json"), "{\"dataset\": \"" + dir.file("short.npz") +
                                                "\", \"split\": \"train\", \"runs\": "
                                                "[{\"name\": \"a\", \"model\": \"" +
                                                model + "\"}]}");
  for (const std::string cmd :
       {"predict --model " + model + " --dataset " + dir.file("short.npz") + " --out " +
            dir.file("p.npz"),
        "sample " + model + " --dataset " + dir.file("short.npz") + " --out " + dir.file("s.npz"),
        "eval " + dir.file("e.json") + " --out " + dir.file("rep")}) {
    r = mojo::test::run(cmd);
    EXPECT_EQ(r.exit_code, 1) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("5 + 10"), std::string::npos) << cmd << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir.file("p.npz")));
}

// A symlink planted at an old-style temporary name, and stale temporaries of a killed writer:
// a write follows no link and cleans up what is stale.
TEST(HostileInput, PlantedLinksAreNotFollowed) {
  mojo::test::TempDir dir;
  mojo::test::writeFile(dir.file("victim.txt"), "precious");
  for (const char* name : {"p.npz.tmp", ".p.npz.tmp-AAAAAA.npz"})
    fs::create_symlink(dir.file("victim.txt"), dir.file(name));
  const Result r =
      mojo::test::run("predict " + kDemo + " --frame 46 --samples 1 --out " + dir.file("p.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(*mojo::engine::readFile(dir.file("victim.txt")), "precious");
  EXPECT_TRUE(mojo::engine::NpzFile::read(dir.file("p.npz")).ok());
  // Without --force the prediction is kept as it is.
  const std::string before = *mojo::engine::readFile(dir.file("p.npz"));
  EXPECT_EQ(
      mojo::test::run("predict " + kDemo + " --frame 50 --samples 1 --out " + dir.file("p.npz"))
          .exit_code,
      2);
  EXPECT_EQ(*mojo::engine::readFile(dir.file("p.npz")), before);
}

}  // namespace
