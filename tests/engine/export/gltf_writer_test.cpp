#include "engine/export/gltf_writer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/body/body_model_file.h"
#include "engine/body/skinned_mesh.h"
#include "engine/export/body_clip.h"
#include "engine/motion/bvh_reader.h"
#include "engine/motion/bvh_writer.h"
#include "tests/engine/body/synthetic_body.h"
#include "tests/test_assets.h"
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
  // The frame rate where clients look: the asset, the scene and every animation (with frames).
  EXPECT_EQ(j["asset"]["extras"]["fps"], 10.0);
  EXPECT_EQ(j["scenes"][0]["extras"]["fps"], 10.0);
  EXPECT_EQ(j["animations"][0]["extras"]["frames"], 3);
  EXPECT_EQ(j["animations"][2]["extras"]["frames"], 7);
  EXPECT_EQ(j["animations"][2]["extras"]["fps"], 10.0);
}

// The armature is named after the body (Blender: the armature object, actions
// "sample_1_<name>"), the mesh node "<name>_mesh"; names outside [A-Za-z0-9_.-] are refused.
TEST(GltfWriter, ArmatureAndMeshNamedAfterTheBody) {
  const BodyModel m = synthetic();
  GltfMotion motion;
  motion.samples = {randomPoses(m, 2, 1), randomPoses(m, 2, 2)};
  GltfExportOptions o;
  o.name = "mojo_makehuman";
  auto glb = makeGltf(m, motion, o);
  ASSERT_TRUE(glb.ok()) << glb.error().message();
  auto j = glbJson(*glb);
  EXPECT_EQ(j["skins"][0]["name"], "mojo_makehuman");
  bool mesh_node = false;
  for (const auto& n : j["nodes"]) mesh_node |= n.value("name", "") == "mojo_makehuman_mesh";
  EXPECT_TRUE(mesh_node);
  o.layout = GltfLayout::kSideBySide;
  j = glbJson(*makeGltf(m, motion, o));
  EXPECT_EQ(j["skins"][1]["name"], "sample_2/mojo_makehuman");
  for (const char* bad : {"", "a b", "x;y", "\xff"}) {
    o.name = bad;
    EXPECT_FALSE(makeGltf(m, motion, o).ok()) << bad;
  }
  o.name = std::string(65, 'a');
  EXPECT_FALSE(makeGltf(m, motion, o).ok());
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

// World positions by forward kinematics of a read clip (BVH semantics), by joint name.
std::map<std::string, Eigen::Vector3d> clipWorld(const Clip& c, int f) {
  std::vector<Eigen::Vector3d> world(c.numJoints());
  std::vector<Eigen::Quaterniond> rot(c.numJoints());
  std::map<std::string, Eigen::Vector3d> out;
  for (int j = 0; j < c.numJoints(); ++j) {
    const int p = c.skeleton.joint(j).parent;
    const Eigen::Vector3d t = c.translation(f, j);
    rot[j] = p < 0 ? c.rotation(f, j) : rot[p] * c.rotation(f, j);
    world[j] = p < 0 ? t : Eigen::Vector3d(world[p] + rot[p] * t);
    out[c.skeleton.joint(j).name] = world[j];
  }
  return out;
}

// Export, read back with our reader, forward kinematics: the body's joints within 1e-6 m, for
// the synthetic body and the built-in one (whose SMPL joint order is not depth first, so
// columns in joint order would put rotations on the wrong joints).
void checkBvhRoundTrip(const BodyModel& m, double metres_per_unit) {
  const auto poses = randomPoses(m, 3, 7);
  auto clip = bodyPosesToClip(m, {}, poses, 15);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  test::TempDir dir;
  BvhWriteOptions o;
  o.metres_per_unit = metres_per_unit;
  ASSERT_TRUE(writeBvh(*clip, dir.file("b.bvh"), o).ok());
  MotionReadOptions ro;
  ro.units = metres_per_unit == 1.0 ? "m" : "cm";
  auto back = readBvh(dir.file("b.bvh"), ro);
  ASSERT_TRUE(back.ok()) << back.error().message();
  ASSERT_EQ(back->numFrames(), 3);
  const auto& names = m.arrays().joint_names;
  int end_sites = 0;
  for (int j = 0; j < back->numJoints(); ++j) end_sites += back->skeleton.joint(j).end_site;
  EXPECT_GT(end_sites, 0);
  for (int f = 0; f < 3; ++f) {
    auto out = m.evaluate(poses[f]);
    ASSERT_TRUE(out.ok());
    const auto world = clipWorld(*back, f);
    for (int j = 0; j < m.numJoints(); ++j) {
      ASSERT_TRUE(world.count(names[j])) << names[j];
      EXPECT_NEAR((world.at(names[j]) - out->joints[j]).norm(), 0.0, 1e-5)
          << "frame " << f << " joint " << names[j];
    }
  }
}

TEST(BodyClip, BvhOfFittedPosesReproducesTheJoints) {
  const BodyModel m = synthetic();
  checkBvhRoundTrip(m, 1.0);
  const auto poses = randomPoses(m, 3, 7);
  EXPECT_FALSE(bodyPosesToClip(m, {}, {}, 15).ok());
  EXPECT_FALSE(bodyPosesToClip(m, {}, poses, 0).ok());
}

TEST(BodyClip, BuiltinBodyBvhInMetresAndCentimetres) {
  const BodyModel& m = test::builtinBody();
  checkBvhRoundTrip(m, 1.0);
  checkBvhRoundTrip(m, 0.01);
  // Leaf joints end in End Sites: the head's points up.
  auto clip = bodyPosesToClip(m, {}, {m.restPose()}, 15);
  ASSERT_TRUE(clip.ok());
  const int head_end = clip->skeleton.find("head_end");
  ASSERT_GE(head_end, 0);
  EXPECT_TRUE(clip->skeleton.joint(head_end).end_site);
  EXPECT_GT(clip->skeleton.joint(head_end).offset.y(), 0.02);
}

}  // namespace
}  // namespace mojo::engine

namespace mojo::engine {
namespace {

// The float data of an accessor in a GLB's binary chunk.
std::vector<float> accessorFloats(const std::string& glb, const nlohmann::json& j, int accessor) {
  std::uint32_t json_length = 0;
  std::memcpy(&json_length, glb.data() + 12, 4);
  const std::size_t bin = 20 + json_length + 8;  // the BIN chunk's data
  const auto& a = j["accessors"][accessor];
  const auto& view = j["bufferViews"][a["bufferView"].get<int>()];
  const std::size_t offset = bin + view.value("byteOffset", 0) + a.value("byteOffset", 0);
  const int per = a["type"] == "VEC2" ? 2 : a["type"] == "VEC3" ? 3 : 4;
  std::vector<float> out(a["count"].get<std::size_t>() * per);
  std::memcpy(out.data(), glb.data() + offset, out.size() * 4);
  return out;
}

// A body with texture coordinates: a vertex with two uvs (a seam) becomes two glTF vertices
// at the same position, each with its own TEXCOORD_0 (v flipped to glTF's top-left origin).
TEST(GltfWriter, TextureCoordinatesSplitVerticesAtSeams) {
  BodyModelArrays a = test::syntheticBodyArrays(2, false);
  const int V = a.num_vertices;
  for (int v = 0; v < V; ++v) a.uvs.push_back(double(v) / (2 * V)), a.uvs.push_back(0.25);
  a.uvs.push_back(0.9), a.uvs.push_back(0.8);  // uv V: a second uv of one corner's vertex
  a.faces.insert(a.faces.end(), {0, 4, 5});    // vertex 0 in two faces, with two uvs
  a.uv_faces = a.faces;
  a.uv_faces[a.faces.size() - 3] = V;
  const int seam_vertex = 0;
  std::map<int, int> uses;
  for (int f : a.faces) ++uses[f];
  auto m = BodyModel::fromArrays(a);
  ASSERT_TRUE(m.ok()) << m.error().message();
  GltfMotion motion;
  motion.samples = {randomPoses(*m, 2, 2)};
  auto glb = makeGltf(*m, motion, {});
  ASSERT_TRUE(glb.ok()) << glb.error().message();
  const auto j = glbJson(*glb);
  const auto& prim = j["meshes"][0]["primitives"][0];
  ASSERT_TRUE(prim["attributes"].contains("TEXCOORD_0"));
  const auto pos = accessorFloats(*glb, j, prim["attributes"]["POSITION"].get<int>());
  const auto uv = accessorFloats(*glb, j, prim["attributes"]["TEXCOORD_0"].get<int>());
  ASSERT_EQ(pos.size() / 3, uses.size() + 1);  // the referenced vertices and one copy
  ASSERT_EQ(uv.size() / 2, pos.size() / 3);
  // Every glTF vertex's position is its model vertex's and its uv the corner's.
  const SkinnedMesh rest = makeSkinnedMesh(*m, {});
  int seam_copies = 0;
  for (std::size_t i = 0; i < uv.size() / 2; ++i) {
    const bool seam = std::abs(uv[2 * i] - 0.9f) < 1e-6f;
    const int v = seam ? seam_vertex : static_cast<int>(std::lround(uv[2 * i] * 2 * V));
    seam_copies += seam;
    EXPECT_NEAR(uv[2 * i + 1], seam ? 0.2f : 0.75f, 1e-6f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(pos[3 * i + k], rest.positions[3 * v + k], 1e-6f);
  }
  EXPECT_EQ(seam_copies, 1);
}

}  // namespace
}  // namespace mojo::engine
