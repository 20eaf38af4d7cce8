// What an exported glTF shows, computed independently of the writer: the file is parsed by
// tinygltf's reader, and every vertex is skinned by the glTF 2.0 rules (node TRS from the
// animation's keyframes, world matrices down the node tree, sum of w_j * world_j * IBM_j); the
// result must equal the engine's own posed body (BodyModel::evaluate) within 1 mm for every
// frame of every sample, in both layouts and both containers (.glb and .gltf).
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_USE_CPP14
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cstring>
#include <random>

#include "engine/export/gltf_writer.h"
#include "engine/io/file_io.h"
#include "tests/test_assets.h"
#include "tests/test_util.h"

namespace mojo::engine {
namespace {

// Element i of a float accessor (any byte stride) as `n` values.
std::vector<double> floats(const tinygltf::Model& m, int accessor, std::size_t i, int n) {
  const auto& a = m.accessors[accessor];
  const auto& v = m.bufferViews[a.bufferView];
  const std::size_t stride = v.byteStride ? v.byteStride : n * sizeof(float);
  const unsigned char* p =
      m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset + i * stride;
  std::vector<double> out(n);
  for (int k = 0; k < n; ++k) {
    float f;
    std::memcpy(&f, p + k * sizeof(float), sizeof f);
    out[k] = f;
  }
  return out;
}

std::vector<int> joints4(const tinygltf::Model& m, int accessor, std::size_t i) {
  const auto& a = m.accessors[accessor];
  const auto& v = m.bufferViews[a.bufferView];
  const int size = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2 : 1;
  const std::size_t stride = v.byteStride ? v.byteStride : 4 * size;
  const unsigned char* p =
      m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset + i * stride;
  std::vector<int> out(4);
  for (int k = 0; k < 4; ++k) {
    if (size == 2) {
      std::uint16_t s;
      std::memcpy(&s, p + 2 * k, 2);
      out[k] = s;
    } else {
      out[k] = p[k];
    }
  }
  return out;
}

// The skinned vertices of the mesh node `mesh_node` at keyframe `key` of `animation`.
std::vector<Eigen::Vector3d> skinnedVertices(const tinygltf::Model& m, int animation, int key,
                                             int mesh_node) {
  std::vector<Eigen::Vector3d> t(m.nodes.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Quaterniond> r(m.nodes.size(), Eigen::Quaterniond::Identity());
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    const auto& node = m.nodes[n];
    if (node.translation.size() == 3)
      t[n] = Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
    if (node.rotation.size() == 4)
      r[n] = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1],
                                node.rotation[2]);
  }
  for (const auto& ch : m.animations[animation].channels) {
    const auto& smp = m.animations[animation].samplers[ch.sampler];
    const std::size_t k =
        std::min<std::size_t>(key, m.accessors[smp.output].count - 1);  // held after the end
    if (ch.target_path == "translation") {
      auto v = floats(m, smp.output, k, 3);
      t[ch.target_node] = Eigen::Vector3d(v[0], v[1], v[2]);
    } else if (ch.target_path == "rotation") {
      auto v = floats(m, smp.output, k, 4);
      r[ch.target_node] = Eigen::Quaterniond(v[3], v[0], v[1], v[2]).normalized();
    }
  }
  std::vector<Eigen::Affine3d> world(m.nodes.size(), Eigen::Affine3d::Identity());
  std::function<void(int, const Eigen::Affine3d&)> walk = [&](int n, const Eigen::Affine3d& up) {
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    local.translate(t[n]);
    local.rotate(r[n]);
    world[n] = up * local;
    for (int c : m.nodes[n].children) walk(c, world[n]);
  };
  for (int root : m.scenes[0].nodes) walk(root, Eigen::Affine3d::Identity());
  const auto& node = m.nodes[mesh_node];
  const auto& skin = m.skins[node.skin];
  const auto& prim = m.meshes[node.mesh].primitives[0];
  const int pos = prim.attributes.at("POSITION"), jn = prim.attributes.at("JOINTS_0"),
            wt = prim.attributes.at("WEIGHTS_0");
  std::vector<Eigen::Affine3d> joint_matrix(skin.joints.size());
  for (std::size_t j = 0; j < skin.joints.size(); ++j) {
    auto ibm = floats(m, skin.inverseBindMatrices, j, 16);
    Eigen::Matrix4d mm;
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row) mm(row, c) = ibm[4 * c + row];  // column-major
    joint_matrix[j] = world[skin.joints[j]] * Eigen::Affine3d(mm);
  }
  std::vector<Eigen::Vector3d> out(m.accessors[pos].count);
  for (std::size_t v = 0; v < out.size(); ++v) {
    auto p = floats(m, pos, v, 3);
    auto w = floats(m, wt, v, 4);
    auto j = joints4(m, jn, v);
    Eigen::Matrix4d blend = Eigen::Matrix4d::Zero();
    for (int k = 0; k < 4; ++k) blend += w[k] * joint_matrix[j[k]].matrix();
    out[v] = (blend * Eigen::Vector4d(p[0], p[1], p[2], 1)).head<3>();
  }
  return out;
}

struct Fixture {
  const BodyModel& body;  // the built-in body
  GltfMotion motion;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x{test::builtinBody(), {}};
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    x.motion.betas = {0.8, -0.5, 0.3};
    auto pose = [&](int f) {
      BodyPose p = x.body.restPose();
      p.betas = x.motion.betas;
      p.betas.resize(x.body.numShapes(), 0.0);
      for (double& a : p.axis_angles) a = u(rng);
      p.translation = {0.2 * f, 0.05 * f, -0.1 * f};
      return p;
    };
    x.motion.history = {pose(0), pose(1)};
    for (int k = 0; k < 3; ++k) x.motion.samples.push_back({pose(2), pose(3 + k)});
    return x;
  }();
  return f;
}

// The largest distance (m) between the glTF's skinned vertices and the engine's posed body.
double worstError(const tinygltf::Model& m, int animation, int key, int mesh_node,
                  const BodyPose& pose, const Eigen::Vector3d& offset) {
  const auto got = skinnedVertices(m, animation, key, mesh_node);
  auto want = fixture().body.evaluate(pose);
  EXPECT_TRUE(want.ok());
  EXPECT_EQ(got.size(), want->vertices.size());
  double worst = 0;
  for (std::size_t v = 0; v < got.size() && v < want->vertices.size(); ++v)
    worst = std::max(worst, (got[v] - (want->vertices[v] + offset)).norm());
  return worst;
}

tinygltf::Model load(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = path.substr(path.size() - 4) == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&m, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  EXPECT_TRUE(ok) << err;
  return m;
}

int nodeNamed(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    if (m.nodes[n].name == name) return static_cast<int>(n);
  return -1;
}

TEST(GltfContent, AnimationPerSampleShowsTheEngineBodies) {
  const auto& f = fixture();
  test::TempDir dir;
  for (const char* name : {"a.glb", "a.gltf"}) {
    GltfExportOptions o;
    ASSERT_TRUE(writeGltf(dir.file(name), f.body, f.motion, o).ok());
    const auto m = load(dir.file(name));
    ASSERT_EQ(m.animations.size(), 4u);  // history + 3 samples
    const int body = nodeNamed(m, "body_mesh");
    ASSERT_GE(body, 0);
    for (int k = 0; k < 3; ++k) {
      std::vector<BodyPose> frames = f.motion.history;
      frames.insert(frames.end(), f.motion.samples[k].begin(), f.motion.samples[k].end());
      for (int key = 0; key < static_cast<int>(frames.size()); ++key)
        EXPECT_LT(worstError(m, k + 1, key, body, frames[key], Eigen::Vector3d::Zero()), 1e-3)
            << name << " sample " << k << " frame " << key;
    }
  }
  // A .gltf file is JSON text, a .glb the binary container.
  EXPECT_EQ(readFile(dir.file("a.glb"))->substr(0, 4), "glTF");
  EXPECT_EQ(readFile(dir.file("a.gltf"))->substr(0, 1), "{");
}

TEST(GltfContent, SideBySideShowsEveryBodyAtItsOffset) {
  const auto& f = fixture();
  test::TempDir dir;
  GltfExportOptions o;
  o.layout = GltfLayout::kSideBySide;
  o.spacing = 1.5;
  ASSERT_TRUE(writeGltf(dir.file("s.glb"), f.body, f.motion, o).ok());
  const auto m = load(dir.file("s.glb"));
  ASSERT_EQ(m.animations.size(), 1u);
  for (int k = 0; k < 3; ++k) {
    const int body = nodeNamed(m, "sample_" + std::to_string(k + 1) + "/body_mesh");
    ASSERT_GE(body, 0) << k;
    std::vector<BodyPose> frames = f.motion.history;
    frames.insert(frames.end(), f.motion.samples[k].begin(), f.motion.samples[k].end());
    const Eigen::Vector3d off((k - 1.0) * 1.5, 0, 0);
    for (int key = 0; key < static_cast<int>(frames.size()); ++key)
      EXPECT_LT(worstError(m, 0, key, body, frames[key], off), 1e-3)
          << "sample " << k << " frame " << key;
  }
}

TEST(GltfContent, ExtrasKeepFileNamesNotFolders) {
  const auto& f = fixture();
  GltfExportOptions o;
  o.extras_json = R"({"mojo": {"clip": "/home/ana/secret/take.bvh", "model": "C:\\x\\m.pt",
                     "layout": "CMU41"}})";
  auto bytes = makeGltf(f.body, f.motion, o);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(bytes->find("/home/ana"), std::string::npos);
  EXPECT_NE(bytes->find("take.bvh"), std::string::npos);
  EXPECT_EQ(bytes->find("C:\\\\x"), std::string::npos);
  EXPECT_NE(bytes->find("CMU41"), std::string::npos);
}

}  // namespace
}  // namespace mojo::engine
