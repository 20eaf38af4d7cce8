// mojo-studio --headless, `mojo render`, `mojo export` as users run them, the exported glTF
// checked by the Khronos validator and by three.js in headless Chromium, and the golden images
// of tests/golden/states.json (MOJO_UPDATE_GOLDEN=1 rewrites the references instead).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/render/image_file.h"
#include "engine/io/file_io.h"
#include "engine/util/process.h"
#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {

namespace fs = std::filesystem;
using mojo::test::run;
using mojo::test::runCommand;

const std::string kDemo = mojo::test::demoClipPath();

mojo::test::Result studio(const std::string& args) {
  return runCommand(std::string(MOJO_STUDIO_BINARY) + " " + args);
}

TEST(MojoStudioHeadless, DemoPredictsRendersAndExits) {
  mojo::test::TempDir dir;
  auto r = studio("--headless --screenshot " + dir.file("shot.png") +
                  " --ui --samples 5 --frame 40 --log " + dir.file("log.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("5 futures in"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("first future on screen"), std::string::npos) << r.output;
  auto img = mojo::app::readImage(dir.file("shot.png"));
  ASSERT_TRUE(img.ok()) << img.error().message();
  EXPECT_EQ(img->width, 1280);
  EXPECT_EQ(img->height, 720);
  auto log = mojo::engine::readFile(dir.file("log.txt"));
  ASSERT_TRUE(log.ok());
  EXPECT_NE(log->find("demo_walk.bvh: 121 frames"), std::string::npos) << *log;
}

// A model trained on size-normalised windows, run without normalisation: the log says so.
TEST(MojoStudioHeadless, WarnsWhenASizeNormalisedModelRunsWithoutNormalisation) {
  mojo::test::TempDir dir;
  ASSERT_EQ(mojo::test::run("prepare " + kDemo + " --out " + dir.file("demo.npz")).exit_code, 0);
  mojo::test::writeFile(dir.file("cfg.json"),
                        mojo::test::tinyTrainConfig(dir.file("demo.npz"), dir.file("run"), 1,
                                                    "\"normalize_size\": true"));
  auto t = mojo::test::run("train " + dir.file("cfg.json"));
  ASSERT_EQ(t.exit_code, 0) << t.output;
  for (const bool normalised : {false, true}) {
    const std::string log_file = dir.file(normalised ? "on.txt" : "off.txt");
    auto r = studio("--headless --model " + dir.file("run/model.pt") + " --samples 2 --frame 40 " +
                    (normalised ? "" : "--no-normalize-size ") + "--log " + log_file +
                    " --screenshot " + dir.file("shot.png"));  // none in the working folder
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto log = mojo::engine::readFile(log_file);
    ASSERT_TRUE(log.ok());
    EXPECT_EQ(log->find("trained on bodies of one size") != std::string::npos, !normalised) << *log;
  }
}

TEST(MojoStudioHeadless, BadFileIsLoggedAndTheAppKeepsRunning) {
  mojo::test::TempDir dir;
  mojo::test::writeFile(dir.file("broken.bvh"), "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  auto r = studio("--headless " + dir.file("broken.bvh") + " --frames 20 --ui --screenshot " +
                  dir.file("shot.png") + " --log " + dir.file("log.txt"));
  // The error is in the log panel, not a crash; headless, the run did not do what it was asked:
  // exit 1, as `mojo render` on the same file (the screenshot still shows the empty scene).
  ASSERT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("the clip could not be read"), std::string::npos) << r.output;
  auto log = mojo::engine::readFile(dir.file("log.txt"));
  ASSERT_TRUE(log.ok());
  EXPECT_NE(log->find("error: "), std::string::npos) << *log;
  EXPECT_NE(log->find("broken.bvh"), std::string::npos) << *log;
  EXPECT_TRUE(fs::exists(dir.file("shot.png")));
}

// The Export dialog's formats, headless (--export): glTF in both layouts (by the view's layout),
// one sample as BVH (--solo), a filmstrip; an existing file is kept and the run exits 1, as does
// an unknown extension.
TEST(MojoStudioHeadless, ExportsEveryFormatAndNeverReplacesAFile) {
  mojo::test::TempDir dir;
  const std::string common = " --headless --samples 3 --frame 40 --export ";
  auto r = studio(kDemo + common + dir.file("a.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto glbJson = [](const std::string& path) {
    const std::string glb = *mojo::engine::readFile(path);
    std::uint32_t chunk = 0;
    std::memcpy(&chunk, glb.data() + 12, 4);
    return nlohmann::json::parse(glb.substr(20, chunk));
  };
  auto a = glbJson(dir.file("a.glb"));
  EXPECT_EQ(a["animations"].size(), 4u);                         // history + 3 samples
  EXPECT_EQ(a["skins"][0]["name"], mojo::test::kMakeHumanBody);  // the default model's body
  EXPECT_FALSE(fs::exists("mojo-studio-headless.png"));          // no stray screenshot
  r = studio(kDemo + common + dir.file("s.glb") + " --layout lineup");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(glbJson(dir.file("s.glb"))["skins"].size(), 3u);  // side by side
  r = studio(kDemo + common + dir.file("b.bvh") + " --solo 2 --face-z");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("info " + dir.file("b.bvh"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frames     60"), std::string::npos) << r.output;
  r = studio(kDemo + common + dir.file("f.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(mojo::app::readImage(dir.file("f.png")).ok());
  // Never replaced: the run fails and the file keeps its bytes.
  mojo::test::writeFile(dir.file("keep.glb"), "mine");
  r = studio(kDemo + common + dir.file("keep.glb"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("exists"), std::string::npos) << r.output;
  EXPECT_EQ(*mojo::engine::readFile(dir.file("keep.glb")), "mine");
  r = studio(kDemo + common + dir.file("x.obj"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(".glb"), std::string::npos) << r.output;
}

TEST(MojoStudioWindow, OpensAGlfwWindowUnderXvfbPredictsAndQuits) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "xvfb-run is not installed (Debian xvfb): the window test did not run";
  mojo::test::TempDir dir;
  auto r = runCommand("xvfb-run -a -s '-screen 0 1280x800x24' " + std::string(MOJO_STUDIO_BINARY) +
                      " --quit-after 6 --samples 5 --frame 40 --play --no-save --settings " +
                      dir.file("s.json") + " --log " + dir.file("log.txt") + " --screenshot " +
                      dir.file("w.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto log = mojo::engine::readFile(dir.file("log.txt"));
  ASSERT_TRUE(log.ok()) << r.output;
  EXPECT_NE(log->find("5 futures in"), std::string::npos) << *log;
  EXPECT_NE(log->find("first future on screen"), std::string::npos) << *log;
  EXPECT_NE(log->find("fps on average"), std::string::npos) << *log;
  EXPECT_EQ(log->find("error: "), std::string::npos) << *log;
  EXPECT_TRUE(fs::exists(dir.file("w.png")));
}

// Quick key taps at about 2 fps (tests/programs/studio_keys.sh): Dear ImGui 1.86 reads keys
// as a state per frame, so a press and release between two frames was lost (Return in the Go to
// frame field: the frame stayed and the app never quit); the Studio holds such a release back
// one frame.
TEST(MojoStudioWindow, QuickKeyTapsAtLowFrameRatesAreNotLost) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0 ||
      std::system("command -v xdotool > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "xvfb-run or xdotool is not installed (Debian xvfb, xdotool)";
  mojo::test::TempDir dir;
  auto r = runCommand("timeout 160 xvfb-run -a -s '-screen 0 1280x800x24' bash " +
                      std::string(MOJO_SOURCE_DIR) + "/tests/programs/studio_keys.sh " +
                      std::string(MOJO_STUDIO_BINARY) + " " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("exit 0"), std::string::npos) << r.output;
  auto settings = mojo::engine::readFile(dir.file("s.json"));
  ASSERT_TRUE(settings.ok()) << r.output;
  const auto j = nlohmann::json::parse(*settings);
  EXPECT_EQ(j["frame"].get<double>(), 12.0) << *settings;
  auto log = mojo::engine::readFile(dir.file("log.txt"));
  ASSERT_TRUE(log.ok());
  // Quit by Ctrl+Q after the keys, long before --quit-after 100.
  const auto drew = log->find("drew ");
  ASSERT_NE(drew, std::string::npos) << *log;
  EXPECT_LT(std::atof(log->c_str() + log->find(" in ", drew) + 4), 60.0) << *log;
}

TEST(MojoStudioHeadless, InvalidOptionsExitWithAMessage) {
  auto r = studio("--headless --samples 99");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("samples: expected 1 to 50"), std::string::npos) << r.output;
  r = studio("--headless --no-such-option");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option --no-such-option"), std::string::npos) << r.output;
  r = studio("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("--layout overlay|lineup|grid"), std::string::npos) << r.output;
}

TEST(MojoRender, ImageFilmstripSequenceAndErrors) {
  mojo::test::TempDir dir;
  auto r =
      run("render " + kDemo + " --samples 3 --frame 50 --width 320 --height 200 --text --out " +
          dir.file("a.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto img = mojo::app::readImage(dir.file("a.png"));
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img->width, 320);
  r = run("render " + kDemo + " --samples 2 --filmstrip --poses 4 --tile 80x100 --out " +
          dir.file("f.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto strip = mojo::app::readImage(dir.file("f.png"));
  ASSERT_TRUE(strip.ok());
  EXPECT_EQ(strip->width, 4 * 80);
  EXPECT_EQ(strip->height, 2 * 100);
  r = run("render " + kDemo + " --samples 1 --sequence --fps 5 --width 64 --height 48 --out " +
          dir.file("seq"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("seq/frame_0000.png")));
  EXPECT_TRUE(fs::exists(dir.file("seq/frame_0019.png")));  // 60 frames at 15 fps -> 4 s at 5 fps
  // A turntable: 2 s at 5 fps = 10 frames around the shown frame.
  r = run("render " + kDemo +
          " --samples 1 --sequence --turntable 2 --fps 5 --frame 50 --width 64 "
          "--height 48 --out " +
          dir.file("tt"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("tt/frame_0009.png")));
  EXPECT_FALSE(fs::exists(dir.file("tt/frame_0010.png")));
  EXPECT_EQ(run("render " + kDemo + " --turntable 2 --out " + dir.file("t.png")).exit_code, 2);
  // Video: an .mp4 with ffmpeg; without it a clear message and the frames are kept.
  r = run("render " + kDemo + " --samples 1 --video --fps 5 --width 64 --height 48 --out " +
          dir.file("v.mp4"));
  if (std::system("command -v ffmpeg > /dev/null 2>&1") == 0) {
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir.file("v.mp4")));
  } else {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("ffmpeg is not installed"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::exists(dir.file("v.mp4.frames/frame_0000.png")));
    EXPECT_FALSE(fs::exists(dir.file("v.mp4")));
  }
  // A path with quotes, semicolons and spaces reaches ffmpeg as one argument (no shell), and an
  // existing OUT.frames folder of the user's is left alone.
  std::filesystem::create_directories(dir.file("x y';touch INJECTED;'.mp4.frames"));
  mojo::test::writeFile(dir.file("x y';touch INJECTED;'.mp4.frames/keep.txt"), "mine");
  const std::string hostile = dir.file("x y';touch INJECTED;'.mp4");
  std::string quoted = "\"";
  for (char c : hostile)
    quoted +=
        (c == '"' || c == '\\' || c == '$' || c == '`') ? std::string("\\") + c : std::string(1, c);
  quoted += "\"";
  r = mojo::test::runCommand("cd " + dir.path().string() + " && " + std::string(MOJO_BINARY) +
                             " render " + kDemo +
                             " --samples 1 --video --fps 5 --width 64 --height 48 --out " + quoted);
  EXPECT_FALSE(fs::exists(dir.file("INJECTED")));
  EXPECT_TRUE(fs::exists(dir.file("x y';touch INJECTED;'.mp4.frames/keep.txt")));
  if (!mojo::engine::findProgram("ffmpeg").empty()) {
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(hostile));
  }
  for (const auto& e : fs::directory_iterator(dir.path()))  // no temporary frames left behind
    EXPECT_EQ(e.path().filename().string().find(".frames-"), std::string::npos) << e.path();
  r = run("render " + dir.file("missing.bvh") + " --out " + dir.file("m.png"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("missing.bvh"), std::string::npos) << r.output;
  r = run("render " + kDemo + " --layout spiral --out " + dir.file("m.png"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("layout: expected overlay, lineup or grid"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir.file("m.png")));
  // Existing files and frames are the user's: refused without --force, replaced with it.
  mojo::test::writeFile(dir.file("mine.png"), "mine");
  r = run("render " + kDemo + " --width 64 --height 48 --out " + dir.file("mine.png"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("exists (use --force"), std::string::npos) << r.output;
  EXPECT_EQ(*mojo::engine::readFile(dir.file("mine.png")), "mine");
  r = run("render " + kDemo + " --samples 1 --sequence --fps 5 --width 64 --height 48 --out " +
          dir.file("seq"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("holds frames already"), std::string::npos) << r.output;
  r = run("render " + kDemo + " --force --width 64 --height 48 --out " + dir.file("mine.png"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(mojo::app::readImage(dir.file("mine.png")).ok());
  // A start frame outside the clip is refused with the range, not clamped.
  r = run("render " + kDemo + " --start-frame 100000 --out " + dir.file("far.png"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("allows predictions from frame"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("far.png")));
}

std::string toolsDir() { return std::string(MOJO_SOURCE_DIR) + "/tools/gltf"; }

bool haveNodeTools() {
  return std::system("command -v node > /dev/null 2>&1") == 0 &&
         fs::exists(toolsDir() + "/node_modules/gltf-validator") &&
         fs::exists(toolsDir() + "/node_modules/three");
}

TEST(MojoExport, GltfPassesTheKhronosValidatorAndLoadsInThreeJs) {
  mojo::test::TempDir dir;
  auto p = run("predict " + kDemo + " --frame 46 --samples 4 --out " + dir.file("p.npz"));
  ASSERT_EQ(p.exit_code, 0) << p.output;
  ASSERT_EQ(run("export " + dir.file("p.npz") + " --out " + dir.file("a.glb")).exit_code, 0);
  ASSERT_EQ(run("export " + dir.file("p.npz") + " --layout side-by-side --out " + dir.file("s.glb"))
                .exit_code,
            0);
  auto b = run("export " + dir.file("p.npz") + " --bvh " + dir.file("s2.bvh") + " --sample 2");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(run("info " + dir.file("s2.bvh")).exit_code, 0);
  // Centimetres for MotionBuilder and Maya: the same skeleton 100 times larger in the file, the
  // same body when read as cm.
  ASSERT_EQ(
      run("export " + dir.file("p.npz") + " --bvh " + dir.file("cm.bvh") + " --sample 2 --units cm")
          .exit_code,
      0);
  auto m_info = run("info --json " + dir.file("s2.bvh"));
  auto cm_info = run("info --json --units cm " + dir.file("cm.bvh"));
  auto mj = nlohmann::json::parse(m_info.output, nullptr, false),
       cj = nlohmann::json::parse(cm_info.output, nullptr, false);
  ASSERT_FALSE(mj.is_discarded() || cj.is_discarded()) << m_info.output << cm_info.output;
  EXPECT_NEAR(mj["height_m"].get<double>(), cj["height_m"].get<double>(), 1e-3);
  EXPECT_EQ(
      run("export " + dir.file("p.npz") + " --bvh " + dir.file("x.bvh") + " --units ft").exit_code,
      2);
  // A .gltf file is glTF JSON (the buffer embedded), not GLB bytes.
  ASSERT_EQ(run("export " + dir.file("p.npz") + " --out " + dir.file("a.gltf")).exit_code, 0);
  EXPECT_EQ(mojo::engine::readFile(dir.file("a.gltf"))->substr(0, 1), "{");
  // Never overwrite without --force; bad layouts and files are refused.
  auto again = run("export " + dir.file("p.npz") + " --out " + dir.file("a.glb"));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find("exists"), std::string::npos);
  EXPECT_EQ(
      run("export " + dir.file("p.npz") + " --layout fan --out " + dir.file("x.glb")).exit_code, 2);
  mojo::test::writeFile(dir.file("junk.npz"), "not a zip");
  EXPECT_EQ(run("export " + dir.file("junk.npz") + " --out " + dir.file("x.glb")).exit_code, 1);
  if (!haveNodeTools())
    GTEST_SKIP()
        << "node or tools/gltf/node_modules missing (scripts/test.sh runs npm install there): "
           "the validator and three.js checks did not run";
  auto v = runCommand("node " + toolsDir() + "/validate.mjs " + dir.file("a.glb") + " " +
                      dir.file("s.glb") + " " + dir.file("a.gltf"));
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("\"errors\": 0"), std::string::npos) << v.output;
  if (!fs::exists("/usr/bin/chromium"))
    GTEST_SKIP() << "Debian chromium is not installed: three.js check skipped";
  auto t = runCommand("node " + toolsDir() + "/three_check.mjs " + dir.file("a.glb") + " " +
                      dir.file("s.glb"));
  ASSERT_EQ(t.exit_code, 0) << t.output;
  // One body: 1 + K animations (history, then history + each future: 60 frames = 59/15 s).
  const auto lines = t.output.substr(0, t.output.find('\n'));
  auto a = nlohmann::json::parse(lines, nullptr, false);
  ASSERT_FALSE(a.is_discarded()) << t.output;
  EXPECT_EQ(a["animations"].get<int>(), 5);
  EXPECT_NEAR(a["durations"][1].get<double>(), 59.0 / 15.0, 1e-4);
  EXPECT_NEAR(a["durations"][0].get<double>(), 14.0 / 15.0, 1e-4);
  EXPECT_EQ(a["skinnedMeshes"].get<int>(), 1);
  EXPECT_EQ(a["extras"]["mojo"]["samples"].get<int>(), 4);
  auto s = nlohmann::json::parse(t.output.substr(t.output.find('\n') + 1), nullptr, false);
  ASSERT_FALSE(s.is_discarded()) << t.output;
  EXPECT_EQ(s["animations"].get<int>(), 1);
  EXPECT_EQ(s["skinnedMeshes"].get<int>(), 4);
}

// A take's glTF (mojo continue, then mojo export) passes the Khronos validator, and in three.js
// its "take" animation lasts the take: (frames - 1) / fps seconds, "history" the clip's part.
TEST(MojoExport, ATakeGltfPassesTheValidatorAndLastsTheTake) {
  mojo::test::TempDir dir;
  auto c =
      run("continue " + kDemo + " --from 40 --seconds 4 --samples 3 --out " + dir.file("t.npz"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  ASSERT_EQ(run("export " + dir.file("t.npz") + " --out " + dir.file("t.glb")).exit_code, 0);
  if (!haveNodeTools())
    GTEST_SKIP() << "node or tools/gltf/node_modules missing: the validator did not run";
  auto v = runCommand("node " + toolsDir() + "/validate.mjs " + dir.file("t.glb"));
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("\"errors\": 0"), std::string::npos) << v.output;
  if (!fs::exists("/usr/bin/chromium")) GTEST_SKIP() << "Debian chromium is not installed";
  auto t = runCommand("node " + toolsDir() + "/three_check.mjs " + dir.file("t.glb"));
  ASSERT_EQ(t.exit_code, 0) << t.output;
  auto a = nlohmann::json::parse(t.output.substr(0, t.output.find('\n')), nullptr, false);
  ASSERT_FALSE(a.is_discarded()) << t.output;
  EXPECT_EQ(a["animations"].get<int>(), 2);  // history, take
  EXPECT_NEAR(a["durations"][0].get<double>(), 39.0 / 15.0, 1e-4);
  EXPECT_NEAR(a["durations"][1].get<double>(), (40 + 60 - 1) / 15.0, 1e-4);
  EXPECT_EQ(a["extras"]["mojo"]["from"].get<int>(), 40);
}

TEST(GoldenImages, StudioStatesMatchTheReferences) {
  const std::string golden = std::string(MOJO_SOURCE_DIR) + "/tests/golden";
  auto text = mojo::engine::readFile(golden + "/states.json");
  ASSERT_TRUE(text.ok());
  const auto cfg = nlohmann::json::parse(*text);
  const bool update = std::getenv("MOJO_UPDATE_GOLDEN") != nullptr;
  const fs::path out = fs::current_path() / "golden_out";
  fs::create_directories(out);
  const double max_mean = cfg["tolerance"]["mean_abs"],
               max_fraction = cfg["tolerance"]["fraction_over"];
  const int threshold = cfg["tolerance"]["threshold"];
  for (const auto& st : cfg["states"]) {
    const std::string name = st["name"];
    const std::string actual = (out / (name + ".png")).string();
    fs::remove(actual);
    auto r = run("render " + std::string(MOJO_SOURCE_DIR) + "/" + cfg["clip"].get<std::string>() +
                 " " + cfg["common_flags"].get<std::string>() + " " +
                 st["flags"].get<std::string>() + " --out " + actual);
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.output;
    const std::string reference = golden + "/" + name + ".png";
    if (update) {
      fs::copy_file(actual, reference, fs::copy_options::overwrite_existing);
      std::printf("updated %s\n", reference.c_str());
      continue;
    }
    ASSERT_TRUE(fs::exists(reference))
        << reference << " is missing: cmake --build build --target update_golden_images";
    auto a = mojo::app::readImage(actual), b = mojo::app::readImage(reference);
    ASSERT_TRUE(a.ok() && b.ok());
    auto d = mojo::app::compareImages(*a, *b, threshold);
    ASSERT_TRUE(d.ok()) << name << ": " << d.error().message();
    const bool ok = d->mean_abs <= max_mean && d->fraction_over <= max_fraction;
    if (!ok) (void)mojo::app::writeImage((out / (name + "_diff.png")).string(), d->diff);
    EXPECT_TRUE(ok) << name << ": mean |difference| " << d->mean_abs << " (max " << max_mean
                    << "), " << 100 * d->fraction_over << " % of pixels off by more than "
                    << threshold << " (max " << 100 * max_fraction << " %); actual " << actual
                    << ", diff " << (out / (name + "_diff.png")).string() << ", reference "
                    << reference;
  }
}

}  // namespace
