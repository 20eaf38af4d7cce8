// Exports imported into Blender (a real client, when installed): `mojo predict` on the demo
// clip, `mojo export` as glTF (one animation per sample; side by side turned to face +Z) and
// as BVH, then tools/blender/check_import.py imports each file and measures what Blender shows
// against the engine's own bodies: every skinned vertex (symmetric nearest-vertex distance)
// and every BVH joint within 1 mm, at several frames of several samples. Also the names a
// Blender user sees: the armature after the body, actions "sample_K_<body>", the frame rate.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/body/body_model_file.h"
#include "engine/export/face_forward.h"
#include "engine/export/prediction_file.h"
#include "engine/export/take_file.h"
#include "engine/util/assets.h"
#include "tests/programs/run_program.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace {

using mojo::test::Result;
using mojo::test::run;
using mojo::test::runCommand;
namespace engine = mojo::engine;

std::string blender() {
  for (const char* p : {"/usr/bin/blender", "/usr/local/bin/blender"})
    if (std::filesystem::exists(p)) return p;
  return "";
}

// The prediction's bodies: [K] samples of history + future poses.
struct Prediction {
  engine::BodyModel body;
  std::string body_path;
  std::vector<std::vector<engine::BodyPose>> frames;  // [K][P + F]
  double fps = 15;
};

Prediction readPrediction(const std::string& path) {
  auto bodies = engine::readPredictionBodies(path);
  EXPECT_TRUE(bodies.ok()) << bodies.error().message();
  auto body_path = engine::bodyFor("", bodies->body_model_hash);
  EXPECT_TRUE(body_path.ok());
  Prediction p{std::move(engine::loadBodyModel(*body_path)).value(), *body_path, {}, bodies->fps};
  for (const auto& future : bodies->futures) {
    std::vector<engine::BodyPose> f = bodies->history;
    f.insert(f.end(), future.begin(), future.end());
    p.frames.push_back(f);
  }
  return p;
}

void writeTruth(const std::string& path, const std::vector<Eigen::Vector3d>& points,
                const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  std::vector<float> v;
  for (const auto& p : points)
    for (int k = 0; k < 3; ++k) v.push_back(static_cast<float>(p[k] + offset[k]));
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
}

TEST(BlenderImport, ExportsShowTheEngineBodiesInBlender) {
  const std::string exe = blender();
  if (exe.empty()) GTEST_SKIP() << "Blender is not installed (apt-get install blender)";
  mojo::test::TempDir dir;
  const std::string demo = mojo::test::demoClipPath();
  // MOJO_BLENDER_TEST_MODEL: another trained model (and so its body, e.g. a MakeHuman-body
  // model from runs/) instead of the shipped one.
  const char* model = std::getenv("MOJO_BLENDER_TEST_MODEL");
  Result r = run("predict " + demo + " --frame 46 --samples 2 --out " + dir.file("p.npz") +
                 (model ? std::string(" --model ") + model : std::string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run("export " + dir.file("p.npz") + " --out " + dir.file("a.glb")).exit_code, 0);
  r = run("export " + dir.file("p.npz") + " --layout side-by-side --spacing 1.5 --face-z --out " +
          dir.file("s.glb"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run("export " + dir.file("p.npz") + " --sample 2 --bvh " + dir.file("b.bvh")).exit_code,
            0);

  Prediction p = readPrediction(dir.file("p.npz"));
  const std::string name = engine::gltfName(engine::bodyStem(p.body_path));
  nlohmann::json checks = nlohmann::json::array();
  int n = 0;
  auto vertices = [&](const engine::BodyPose& pose) { return p.body.evaluate(pose)->vertices; };
  // One animation per sample: frame f of action sample_K shows history + future frame f.
  for (auto [k, f] : {std::pair{0, 0}, {0, 20}, {1, 59}}) {
    const std::string truth = dir.file("t" + std::to_string(n++) + ".f32");
    writeTruth(truth, vertices(p.frames[k][f]));
    checks.push_back({{"kind", "gltf"},
                      {"file", dir.file("a.glb")},
                      {"fps", p.fps},
                      {"action", "sample_" + std::to_string(k + 1) + "_" + name},
                      {"frame", f},
                      {"objects", {name + "_mesh"}},
                      {"truth", truth}});
  }
  // Side by side, turned so the last observed body faces +Z: both bodies at frame 40.
  engine::GltfMotion moved;
  moved.history.assign(p.frames[0].begin(), p.frames[0].begin() + 15);
  for (const auto& s : p.frames) moved.samples.emplace_back(s.begin() + 15, s.end());
  ASSERT_TRUE(engine::faceForward(p.body, &moved).ok());
  {
    std::vector<Eigen::Vector3d> both;
    for (int k = 0; k < 2; ++k) {
      auto v = vertices(moved.samples[k][40 - 15]);
      for (auto& x : v) x.x() += (k - 0.5) * 1.5;
      both.insert(both.end(), v.begin(), v.end());
    }
    const std::string truth = dir.file("t" + std::to_string(n++) + ".f32");
    writeTruth(truth, both);
    checks.push_back({{"kind", "gltf"},
                      {"file", dir.file("s.glb")},
                      {"fps", p.fps},
                      {"action", ""},
                      {"frame", 40},
                      {"objects", {"sample_1/" + name + "_mesh", "sample_2/" + name + "_mesh"}},
                      {"truth", truth}});
  }
  // BVH of sample 2: every joint at frames 10 and 50.
  for (int f : {10, 50}) {
    const std::string truth = dir.file("t" + std::to_string(n++) + ".f32");
    writeTruth(truth, p.body.evaluate(p.frames[1][f])->joints);
    checks.push_back({{"kind", "bvh"},
                      {"file", dir.file("b.bvh")},
                      {"frame", f},
                      {"joints", p.body.arrays().joint_names},
                      {"truth", truth}});
  }
  std::ofstream(dir.file("manifest.json")) << nlohmann::json{{"checks", checks}}.dump();
  r = runCommand(exe + " -b --factory-startup -noaudio --python " + std::string(MOJO_SOURCE_DIR) +
                 "/tools/blender/check_import.py -- " + dir.file("manifest.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<nlohmann::json> reports;
  for (std::size_t at = r.output.find("MOJO_CHECK "); at != std::string::npos;
       at = r.output.find("MOJO_CHECK ", at + 1))
    reports.push_back(
        nlohmann::json::parse(r.output.substr(at + 11, r.output.find('\n', at) - at - 11)));
  ASSERT_EQ(reports.size(), checks.size()) << r.output;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const auto& rep = reports[i];
    std::printf("%s: %s worst %.6f m\n", rep["kind"].get<std::string>().c_str(),
                rep["file"].get<std::string>().c_str(), rep["worst_m"].get<double>());
    EXPECT_LT(rep["worst_m"].get<double>(), 1e-3) << rep.dump();
    EXPECT_NEAR(rep["fps"].get<double>(), p.fps, 1e-6) << rep.dump();
  }
  // The names a Blender user sees.
  const auto& a = reports[0];
  EXPECT_NE(std::find(a["objects"].begin(), a["objects"].end(), name), a["objects"].end())
      << a.dump();
  for (const char* action : {"history_", "sample_1_", "sample_2_"})
    EXPECT_NE(std::find(a["actions"].begin(), a["actions"].end(), action + name),
              a["actions"].end())
        << action << name << " in " << a["actions"].dump();
  EXPECT_EQ(reports.back()["bones"].size(), p.body.arrays().joint_names.size());
}

// A take (mojo continue) exported as glTF and BVH shows the take's bodies in Blender: the skinned
// mesh of action "take_<body>" at a frame of the clip, the first frame after the seam and the
// last, and every BVH joint, each within 1 mm of the engine's evaluation of the take's body.
TEST(BlenderImport, ATakeExportShowsTheTakesBodies) {
  const std::string exe = blender();
  if (exe.empty()) GTEST_SKIP() << "Blender is not installed (apt-get install blender)";
  mojo::test::TempDir dir;
  Result r = run("continue " + mojo::test::demoClipPath() + " --from 60 --seconds 4 --samples 3 " +
                 "--out " + dir.file("t.npz"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run("export " + dir.file("t.npz") + " --out " + dir.file("t.glb")).exit_code, 0);
  ASSERT_EQ(run("export " + dir.file("t.npz") + " --bvh " + dir.file("t.bvh")).exit_code, 0);
  auto take = engine::readTake(dir.file("t.npz"));
  ASSERT_TRUE(take.ok()) << take.error().message();
  auto body_path = engine::bodyFor("", take->body_model_hash);
  ASSERT_TRUE(body_path.ok());
  const engine::BodyModel body = std::move(engine::loadBodyModel(*body_path)).value();
  const std::string name = engine::gltfName(engine::bodyStem(*body_path));
  nlohmann::json checks = nlohmann::json::array();
  int n = 0;
  const int last = take->frames() - 1;
  for (int f : {10, 60, last}) {
    const std::string truth = dir.file("g" + std::to_string(n++) + ".f32");
    writeTruth(truth, body.evaluate(take->bodyAt(f))->vertices);
    checks.push_back({{"kind", "gltf"},
                      {"file", dir.file("t.glb")},
                      {"fps", take->fps},
                      {"action", "take_" + name},
                      {"frame", f},
                      {"objects", {name + "_mesh"}},
                      {"truth", truth}});
  }
  for (int f : {30, last}) {
    const std::string truth = dir.file("b" + std::to_string(n++) + ".f32");
    writeTruth(truth, body.evaluate(take->bodyAt(f))->joints);
    checks.push_back({{"kind", "bvh"},
                      {"file", dir.file("t.bvh")},
                      {"frame", f},
                      {"joints", body.arrays().joint_names},
                      {"truth", truth}});
  }
  std::ofstream(dir.file("manifest.json")) << nlohmann::json{{"checks", checks}}.dump();
  r = runCommand(exe + " -b --factory-startup -noaudio --python " + std::string(MOJO_SOURCE_DIR) +
                 "/tools/blender/check_import.py -- " + dir.file("manifest.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int reports = 0;
  for (std::size_t at = r.output.find("MOJO_CHECK "); at != std::string::npos;
       at = r.output.find("MOJO_CHECK ", at + 1), ++reports) {
    const auto rep =
        nlohmann::json::parse(r.output.substr(at + 11, r.output.find('\n', at) - at - 11));
    std::printf("take %s: worst %.6f m\n", rep["kind"].get<std::string>().c_str(),
                rep["worst_m"].get<double>());
    EXPECT_LT(rep["worst_m"].get<double>(), 1e-3) << rep.dump();
  }
  EXPECT_EQ(reports, static_cast<int>(checks.size())) << r.output;
}

}  // namespace
