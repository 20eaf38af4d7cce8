#include "engine/export/gltf_writer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/export/body_clip.h"
#include "engine/motion/bvh_reader.h"
#include "engine/motion/bvh_writer.h"
#include "tests/engine/body/synthetic_body.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

BodyModel synthetic() {
  auto m = BodyModel::fromArrays(test::syntheticBodyArrays(2, false));
  EXPECT_TRUE(m.ok());
  return *m;
}

std::vector<BodyPose> randomPoses(const BodyModel& m, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<BodyPose> out;
  for (int f = 0; f < frames; ++f) {
    BodyPose p = m.restPose();
    for (double& a : p.axis_angles) a = u(rng);
    p.translation = {0.1 * f, 0, 0.05 * f};
    out.push_back(p);
  }
  return out;
}

// The JSON chunk of a GLB (header 12 bytes, then chunk length, type "JSON", data).
nlohmann::json glbJson(const std::string& glb) {
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  std::uint32_t version = 0, length = 0, chunk = 0;
  std::memcpy(&version, glb.data() + 4, 4);
  std::memcpy(&length, glb.data() + 8, 4);
  std::memcpy(&chunk, glb.data() + 12, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(length, glb.size());
  EXPECT_EQ(glb.substr(16, 4), "JSON");
  return nlohmann::json::parse(glb.substr(20, chunk));
}

TEST(GltfWriter, OneBodyWithAnAnimationPerSample) {
  const BodyModel m = synthetic();
  GltfMotion motion;
  motion.history = randomPoses(m, 3, 1);
  motion.samples = {randomPoses(m, 4, 2), randomPoses(m, 4, 3)};
  GltfExportOptions o;
  o.fps = 10;
  o.extras_json = R"({"mojo": {"seed": 5}})";
  auto glb = makeGltf(m, motion, o);
  ASSERT_TRUE(glb.ok()) << glb.error().message();
  const auto j = glbJson(*glb);
  EXPECT_EQ(j["asset"]["version"], "2.0");
  EXPECT_EQ(j["asset"]["extras"]["mojo"]["seed"], 5);
  ASSERT_EQ(j["animations"].size(), 3u);  // history + 2 samples
  EXPECT_EQ(j["animations"][0]["name"], "history");
  EXPECT_EQ(j["animations"][2]["name"], "sample_2");
  EXPECT_EQ(j["skins"].size(), 1u);
  EXPECT_EQ(j["skins"][0]["joints"].size(), 5u);
  // 5 rotation channels + 1 root translation per animation; times k / fps.
  EXPECT_EQ(j["animations"][1]["channels"].size(), 6u);
  const int input = j["animations"][1]["samplers"][0]["input"];
  EXPECT_EQ(j["accessors"][input]["count"], 7);  // 3 history + 4 future frames
  EXPECT_NEAR(j["accessors"][input]["max"][0].get<double>(), 0.6, 1e-6);
  const auto& prim = j["meshes"][0]["primitives"][0];
  EXPECT_EQ(j["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"], 60);
  EXPECT_EQ(j["accessors"][prim["attributes"]["JOINTS_0"].get<int>()]["componentType"], 5123);
}

TEST(GltfWriter, SideBySideHasOneSkeletonPerSample) {
  const BodyModel m = synthetic();
  GltfMotion motion;
  motion.samples = {randomPoses(m, 4, 2), randomPoses(m, 2, 3), randomPoses(m, 4, 4)};
  GltfExportOptions o;
  o.layout = GltfLayout::kSideBySide;
  auto glb = makeGltf(m, motion, o);
  ASSERT_TRUE(glb.ok()) << glb.error().message();
  const auto j = glbJson(*glb);
  EXPECT_EQ(j["skins"].size(), 3u);
  ASSERT_EQ(j["animations"].size(), 1u);
  EXPECT_EQ(j["animations"][0]["channels"].size(), 18u);
}

TEST(GltfWriter, BadInputIsRefused) {
  const BodyModel m = synthetic();
  GltfMotion motion;
  GltfExportOptions o;
  EXPECT_FALSE(makeGltf(m, motion, o).ok());  // nothing to export
  motion.samples = {randomPoses(m, 2, 1)};
  motion.samples[0][1].axis_angles[4] = std::nan("");
  auto e = makeGltf(m, motion, o);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message().find("sample 1 frame 1"), std::string::npos);
  motion.samples = {randomPoses(m, 2, 1)};
  o.fps = 0;
  EXPECT_FALSE(makeGltf(m, motion, o).ok());
  o.fps = 15, o.extras_json = "[1]";
  EXPECT_FALSE(makeGltf(m, motion, o).ok());
  o.extras_json.clear();
  test::TempDir dir;
  EXPECT_TRUE(writeGltf(dir.file("a.glb"), m, motion, o).ok());
  EXPECT_FALSE(writeGltf(dir.file("no/such/folder/a.glb"), m, motion, o).ok());
}

TEST(BodyClip, BvhOfFittedPosesReproducesTheJoints) {
  const BodyModel m = synthetic();
  const auto poses = randomPoses(m, 3, 7);
  auto clip = bodyPosesToClip(m, {}, poses, 15);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  test::TempDir dir;
  ASSERT_TRUE(writeBvh(*clip, dir.file("b.bvh")).ok());
  auto back = readBvh(dir.file("b.bvh"));
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->numFrames(), 3);
  for (int f = 0; f < 3; ++f) {
    auto out = m.evaluate(poses[f]);
    ASSERT_TRUE(out.ok());
    // World joint positions by forward kinematics of the read clip.
    std::vector<Eigen::Vector3d> world(back->numJoints());
    std::vector<Eigen::Quaterniond> rot(back->numJoints());
    for (int j = 0; j < back->numJoints(); ++j) {
      const int p = back->skeleton.joint(j).parent;
      const Eigen::Vector3d t = back->translation(f, j);
      rot[j] = p < 0 ? back->rotation(f, j) : rot[p] * back->rotation(f, j);
      world[j] = p < 0 ? t : Eigen::Vector3d(world[p] + rot[p] * t);
    }
    for (int j = 0; j < m.numJoints(); ++j)
      EXPECT_NEAR((world[j] - out->joints[j]).norm(), 0.0, 1e-6) << "frame " << f << " joint " << j;
  }
  EXPECT_FALSE(bodyPosesToClip(m, {}, {}, 15).ok());
  EXPECT_FALSE(bodyPosesToClip(m, {}, poses, 0).ok());
}

}  // namespace
}  // namespace mojo::engine
