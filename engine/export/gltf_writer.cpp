#include "engine/export/gltf_writer.h"

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_USE_CPP14
#include <tiny_gltf.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/body/skinned_mesh.h"
#include "engine/io/file_io.h"

namespace mojo::engine {
namespace {

// Appends raw bytes to buffer 0 (4-byte aligned) and returns a new buffer view's index.
int addView(tinygltf::Model* m, const void* data, std::size_t bytes, int target = 0) {
  auto& buf = m->buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = buf.size();
  v.byteLength = bytes;
  if (target) v.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  m->bufferViews.push_back(v);
  return static_cast<int>(m->bufferViews.size() - 1);
}

int addAccessor(tinygltf::Model* m, int view, int component, int type, std::size_t count,
                std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m->accessors.push_back(a);
  return static_cast<int>(m->accessors.size() - 1);
}

tinygltf::Value toValue(const nlohmann::json& j) {
  if (j.is_object()) {
    tinygltf::Value::Object o;
    for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = toValue(*it);
    return tinygltf::Value(o);
  }
  if (j.is_array()) {
    tinygltf::Value::Array a;
    for (const auto& e : j) a.push_back(toValue(e));
    return tinygltf::Value(a);
  }
  if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
  if (j.is_number_integer()) return tinygltf::Value(static_cast<int>(j.get<long long>()));
  if (j.is_number()) return tinygltf::Value(j.get<double>());
  if (j.is_string()) {
    // Absolute paths name the user's folders: a shared file keeps only the file name.
    std::string v = j.get<std::string>();
    const bool absolute = (!v.empty() && (v[0] == '/' || v[0] == '~')) ||
                          (v.size() > 2 && v[1] == ':' && (v[2] == '\\' || v[2] == '/'));
    if (absolute) v = v.substr(v.find_last_of("/\\") + 1);
    return tinygltf::Value(v);
  }
  return tinygltf::Value();
}

struct Skeleton {
  int root_node = 0;
  std::vector<int> joint_nodes;
  int skin = 0;
};

// Joint nodes (rest offsets as translations), the skin with inverse bind matrices, and the mesh
// node that uses it. The skeleton root is placed at `offset` (metres, glTF frame).
Skeleton addSkeleton(tinygltf::Model* m, const BodyModel& model, const SkinnedMesh& mesh,
                     int mesh_index, const std::string& prefix, const std::string& name,
                     const Eigen::Vector3d& offset, int ibm_accessor, tinygltf::Scene* scene) {
  Skeleton s;
  const int J = model.numJoints();
  const auto& names = model.arrays().joint_names;
  const int first = static_cast<int>(m->nodes.size());
  for (int j = 0; j < J; ++j) {
    tinygltf::Node n;
    n.name = prefix + (j < static_cast<int>(names.size()) ? names[j] : "joint" + std::to_string(j));
    const int p = mesh.parents[j];
    const Eigen::Vector3d t = p < 0 ? Eigen::Vector3d(mesh.rest_joints[j] + offset)
                                    : Eigen::Vector3d(mesh.rest_joints[j] - mesh.rest_joints[p]);
    n.translation = {t[0], t[1], t[2]};
    m->nodes.push_back(n);
    s.joint_nodes.push_back(first + j);
  }
  for (int j = 0; j < J; ++j) {
    const int p = mesh.parents[j];
    if (p >= 0)
      m->nodes[first + p].children.push_back(first + j);
    else
      s.root_node = first + j;
  }
  tinygltf::Skin skin;
  skin.name = prefix + name;
  skin.joints = s.joint_nodes;
  skin.skeleton = s.root_node;
  skin.inverseBindMatrices = ibm_accessor;
  m->skins.push_back(skin);
  s.skin = static_cast<int>(m->skins.size() - 1);
  tinygltf::Node body;
  body.name = prefix + name + "_mesh";
  body.mesh = mesh_index;
  body.skin = s.skin;
  m->nodes.push_back(body);
  scene->nodes.push_back(s.root_node);
  scene->nodes.push_back(static_cast<int>(m->nodes.size() - 1));
  // The inverse bind matrices depend on the offset: translate by -(J_j + root offset).
  return s;
}

// One sampled channel: `values` ([frames * width] floats) at the times of `time_accessor`.
void addSampledChannel(tinygltf::Model* m, tinygltf::Animation* anim, int time_accessor,
                       const std::vector<float>& values, int type, std::size_t frames, int node,
                       const char* path) {
  const int view = addView(m, values.data(), values.size() * sizeof(float));
  tinygltf::AnimationSampler smp;
  smp.input = time_accessor;
  smp.output = addAccessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, type, frames);
  smp.interpolation = "LINEAR";
  anim->samplers.push_back(smp);
  tinygltf::AnimationChannel ch;
  ch.sampler = static_cast<int>(anim->samplers.size() - 1);
  ch.target_node = node;
  ch.target_path = path;
  anim->channels.push_back(ch);
}

// One animation's channels for a skeleton: rotations of every joint, translation of the root.
void addChannels(tinygltf::Model* m, tinygltf::Animation* anim, const BodyModel& model,
                 const SkinnedMesh& mesh, const Skeleton& s, const std::vector<BodyPose>& frames,
                 const Eigen::Vector3d& offset, int time_accessor) {
  const int J = model.numJoints();
  const std::size_t F = frames.size();
  for (int j = 0; j < J; ++j) {
    std::vector<float> q(4 * F);
    for (std::size_t f = 0; f < F; ++f) {
      Eigen::Quaterniond r(jointRotation(frames[f], j));
      r.normalize();
      q[4 * f] = float(r.x()), q[4 * f + 1] = float(r.y()), q[4 * f + 2] = float(r.z()),
            q[4 * f + 3] = float(r.w());
    }
    addSampledChannel(m, anim, time_accessor, q, TINYGLTF_TYPE_VEC4, F, s.joint_nodes[j],
                      "rotation");
  }
  std::vector<float> t(3 * F);
  for (std::size_t f = 0; f < F; ++f) {
    const Eigen::Vector3d p = mesh.rest_joints[0] + frames[f].translation + offset;
    t[3 * f] = float(p[0]), t[3 * f + 1] = float(p[1]), t[3 * f + 2] = float(p[2]);
  }
  addSampledChannel(m, anim, time_accessor, t, TINYGLTF_TYPE_VEC3, F, s.joint_nodes[0],
                    "translation");
}

// A model with texture coordinates (the MakeHuman body): the mesh's vertices split wherever
// a vertex has several uvs (glTF has one uv per vertex), every copy with the vertex's position,
// normal and skin; *texcoords receives [V', 2] in glTF's convention (v down: 1 - v).
SkinnedMesh withTexcoords(const BodyModel& model, SkinnedMesh mesh, std::vector<float>* texcoords) {
  texcoords->clear();
  if (!model.hasUvs()) return mesh;
  const auto& uvs = model.arrays().uvs;
  const auto& ft = model.arrays().uv_faces;
  std::map<std::pair<std::uint32_t, std::int32_t>, std::uint32_t> index;
  SkinnedMesh out = mesh;
  out.positions.clear(), out.normals.clear(), out.joints.clear(), out.weights.clear();
  out.joints8.clear(), out.weights8.clear();
  for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
    const std::uint32_t v = mesh.indices[c];
    const auto key = std::make_pair(v, ft[c]);
    auto [it, fresh] = index.emplace(key, static_cast<std::uint32_t>(index.size()));
    if (fresh) {
      for (int k = 0; k < 3; ++k) out.positions.push_back(mesh.positions[3 * v + k]);
      for (int k = 0; k < 3; ++k) out.normals.push_back(mesh.normals[3 * v + k]);
      for (int k = 0; k < 4; ++k) out.joints.push_back(mesh.joints[4 * v + k]);
      for (int k = 0; k < 4; ++k) out.weights.push_back(mesh.weights[4 * v + k]);
      if (!mesh.weights8.empty()) {
        for (int k = 0; k < 8; ++k) out.joints8.push_back(mesh.joints8[8 * v + k]);
        for (int k = 0; k < 8; ++k) out.weights8.push_back(mesh.weights8[8 * v + k]);
      }
      texcoords->push_back(static_cast<float>(uvs[2 * ft[c]]));
      texcoords->push_back(static_cast<float>(1.0 - uvs[2 * ft[c] + 1]));
    }
    out.indices[c] = it->second;
  }
  out.num_vertices = static_cast<int>(index.size());
  return out;
}

int addTimes(tinygltf::Model* m, std::size_t frames, double fps) {
  std::vector<float> t(frames);
  for (std::size_t f = 0; f < frames; ++f) t[f] = float(f / fps);
  const int view = addView(m, t.data(), t.size() * sizeof(float));
  return addAccessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, frames,
                     {t.front()}, {t.back()});
}

// Every frame has 3 J finite pose values.
Status checkFrames(const std::vector<BodyPose>& frames, const std::string& what, int J) {
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (static_cast<int>(frames[f].axis_angles.size()) != 3 * J)
      return Error("gltf: " + what + " frame " + std::to_string(f) + " has " +
                   std::to_string(frames[f].axis_angles.size()) + " pose values, expected " +
                   std::to_string(3 * J));
    for (double v : frames[f].axis_angles)
      if (!std::isfinite(v))
        return Error("gltf: " + what + " frame " + std::to_string(f) + " is not finite");
  }
  return Status();
}

Status checkMotion(const BodyModel& model, const GltfMotion& motion) {
  if (motion.samples.empty() && motion.history.empty()) return Error("gltf: no frames to export");
  if (model.numJoints() > 65535) return Error("gltf: too many joints");
  const int J = model.numJoints();
  MOJO_RETURN_IF_ERROR(checkFrames(motion.history, "history", J));
  for (std::size_t k = 0; k < motion.samples.size(); ++k) {
    MOJO_RETURN_IF_ERROR(checkFrames(motion.samples[k], "sample " + std::to_string(k + 1), J));
    if (motion.samples[k].empty())
      return Error("gltf: sample " + std::to_string(k + 1) + " has no frames");
  }
  return Status();
}

// An animation's extras: its frame rate and number of keyframes.
tinygltf::Value frameExtras(const GltfExportOptions& o, std::size_t frames) {
  return toValue(nlohmann::json{{"fps", o.fps}, {"frames", frames}});
}

std::string sampleName(const GltfMotion& motion, std::size_t k) {
  return k < motion.sample_names.size() ? motion.sample_names[k]
                                        : "sample_" + std::to_string(k + 1);
}

// A vertex attribute's accessor over a new array-buffer view.
int addAttribute(tinygltf::Model* m, const void* data, std::size_t bytes, int component, int type,
                 std::size_t count, std::vector<double> min = {}, std::vector<double> max = {}) {
  return addAccessor(m, addView(m, data, bytes, TINYGLTF_TARGET_ARRAY_BUFFER), component, type,
                     count, std::move(min), std::move(max));
}

// Skin: 4 influences per vertex, or 8 in two sets (JOINTS_0/1, WEIGHTS_0/1) where the body has
// vertices with more than 4 (glTF's weights then sum to 1 over both sets). Unused slots are 0
// with joint index 0 (allowed).
void addSkinAttributes(tinygltf::Model* m, const SkinnedMesh& mesh, tinygltf::Primitive* prim) {
  const std::size_t V = mesh.num_vertices;
  std::vector<std::uint16_t> joint_sets[2];
  std::vector<float> weight_sets[2];
  const int sets = mesh.weights8.empty() ? 1 : 2;
  if (sets == 1) {
    joint_sets[0] = mesh.joints, weight_sets[0] = mesh.weights;
  } else {
    for (std::size_t v = 0; v < V; ++v)
      for (int s = 0; s < 2; ++s)
        for (int k = 0; k < 4; ++k) {
          joint_sets[s].push_back(mesh.joints8[8 * v + 4 * s + k]);
          weight_sets[s].push_back(mesh.weights8[8 * v + 4 * s + k]);
        }
  }
  for (int s = 0; s < sets; ++s) {
    prim->attributes["JOINTS_" + std::to_string(s)] =
        addAttribute(m, joint_sets[s].data(), joint_sets[s].size() * 2,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, V);
    prim->attributes["WEIGHTS_" + std::to_string(s)] =
        addAttribute(m, weight_sets[s].data(), weight_sets[s].size() * 4,
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, V);
  }
}

// The mesh 0 and its material 0: positions (rest, shaped, metres), normals, 4 or 8 joints +
// weights, uvs when the model has them, triangles.
void addBodyMesh(tinygltf::Model* m, const SkinnedMesh& mesh, const std::vector<float>& texcoords) {
  const std::size_t V = mesh.num_vertices;
  std::vector<double> lo(3, 1e30), hi(3, -1e30);
  for (std::size_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k)
      lo[k] = std::min(lo[k], double(mesh.positions[3 * v + k])),
      hi[k] = std::max(hi[k], double(mesh.positions[3 * v + k]));
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      addAttribute(m, mesh.positions.data(), mesh.positions.size() * 4,
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V, lo, hi);
  prim.attributes["NORMAL"] = addAttribute(m, mesh.normals.data(), mesh.normals.size() * 4,
                                           TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V);
  addSkinAttributes(m, mesh, &prim);
  if (!texcoords.empty()) {
    prim.attributes["TEXCOORD_0"] =
        addAttribute(m, texcoords.data(), texcoords.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                     TINYGLTF_TYPE_VEC2, texcoords.size() / 2);
  }
  prim.indices =
      addAccessor(m,
                  addView(m, mesh.indices.data(), mesh.indices.size() * 4,
                          TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, mesh.indices.size());
  tinygltf::Material mat;
  mat.name = "body";
  mat.pbrMetallicRoughness.baseColorFactor = {0.72, 0.74, 0.8, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.7;
  m->materials.push_back(mat);
  prim.material = 0;
  tinygltf::Mesh gm;
  gm.name = "body";
  gm.primitives.push_back(prim);
  m->meshes.push_back(gm);
}

// Inverse bind matrices of the mesh bound at `off` (metres): translate by -(J_j + off).
int addInverseBinds(tinygltf::Model* m, const SkinnedMesh& mesh, int J,
                    const Eigen::Vector3d& off) {
  std::vector<float> ibm(16 * J, 0.0f);
  for (int j = 0; j < J; ++j) {
    float* a = &ibm[16 * j];
    a[0] = a[5] = a[10] = a[15] = 1.0f;
    const Eigen::Vector3d p = mesh.rest_joints[j] + off;
    a[12] = float(-p[0]), a[13] = float(-p[1]), a[14] = float(-p[2]);
  }
  return addAccessor(m, addView(m, ibm.data(), ibm.size() * 4), TINYGLTF_COMPONENT_TYPE_FLOAT,
                     TINYGLTF_TYPE_MAT4, J);
}

// The history followed by sample k.
std::vector<BodyPose> sampleFrames(const GltfMotion& motion, std::size_t k) {
  std::vector<BodyPose> frames = motion.history;
  frames.insert(frames.end(), motion.samples[k].begin(), motion.samples[k].end());
  return frames;
}

// GltfLayout::kAnimationPerSample: one skeleton at the origin, the history and each sample
// (history included) as its own animation.
void addAnimationPerSample(tinygltf::Model* m, const BodyModel& model, const SkinnedMesh& mesh,
                           const GltfMotion& motion, const GltfExportOptions& o,
                           tinygltf::Scene* scene) {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const Skeleton s = addSkeleton(m, model, mesh, 0, "", o.name, zero,
                                 addInverseBinds(m, mesh, model.numJoints(), zero), scene);
  if (!motion.history.empty()) {
    tinygltf::Animation a;
    a.name = "history";
    a.extras = frameExtras(o, motion.history.size());
    addChannels(m, &a, model, mesh, s, motion.history, zero,
                addTimes(m, motion.history.size(), o.fps));
    m->animations.push_back(a);
  }
  for (std::size_t k = 0; k < motion.samples.size(); ++k) {
    const std::vector<BodyPose> frames = sampleFrames(motion, k);
    tinygltf::Animation a;
    a.name = sampleName(motion, k);
    a.extras = frameExtras(o, frames.size());
    addChannels(m, &a, model, mesh, s, frames, zero, addTimes(m, frames.size(), o.fps));
    m->animations.push_back(a);
  }
}

// One skeleton per sample side by side (o.spacing metres apart along x), all in one animation;
// shorter samples hold their last pose.
void addSamplesSideBySide(tinygltf::Model* m, const BodyModel& model, const SkinnedMesh& mesh,
                          const GltfMotion& motion, const GltfExportOptions& o,
                          tinygltf::Scene* scene) {
  tinygltf::Animation a;
  a.name = "all samples";
  const std::size_t K = motion.samples.size();
  std::size_t longest = 0;
  for (const auto& smp : motion.samples)
    longest = std::max(longest, motion.history.size() + smp.size());
  const int times = addTimes(m, std::max<std::size_t>(1, longest), o.fps);
  a.extras = frameExtras(o, std::max<std::size_t>(1, longest));
  // Every skeleton binds the one mesh at the origin: the inverse bind matrices are those of
  // the rest joints, and the offset is only in the root's translation (an offset inside them
  // would be turned by every joint's rotation and tear the body apart).
  const int binds = addInverseBinds(m, mesh, model.numJoints(), Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < K; ++k) {
    const Eigen::Vector3d off((double(k) - 0.5 * double(K - 1)) * o.spacing, 0, 0);
    const Skeleton s =
        addSkeleton(m, model, mesh, 0, sampleName(motion, k) + "/", o.name, off, binds, scene);
    std::vector<BodyPose> frames = sampleFrames(motion, k);
    while (frames.size() < longest) frames.push_back(frames.back());  // hold the last pose
    addChannels(m, &a, model, mesh, s, frames, off, times);
  }
  if (K > 0) m->animations.push_back(a);
}

}  // namespace

std::string gltfName(const std::string& text) {
  std::string out = text.substr(0, 64);
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) c = '_';
  return out.empty() ? "body" : out;
}

Status GltfExportOptions::validate() const {
  if (!(fps > 0 && fps <= 1000)) return Error("gltf: fps must be in (0, 1000]");
  if (!(spacing >= 0 && spacing <= 100)) return Error("gltf: spacing must be 0 to 100 metres");
  if (name.empty() || name.size() > 64)
    return Error("gltf: name must have 1 to 64 characters, got " + std::to_string(name.size()));
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return Error("gltf: name \"" + name + "\" may hold only letters, digits, '_', '-' and '.'");
  if (!extras_json.empty()) {
    auto j = nlohmann::json::parse(extras_json, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return Error("gltf: extras must be a JSON object");
  }
  return Status();
}

Expected<std::string> makeGltf(const BodyModel& model, const GltfMotion& motion,
                               const GltfExportOptions& o) {
  MOJO_RETURN_IF_ERROR(o.validate());
  MOJO_RETURN_IF_ERROR(checkMotion(model, motion));
  std::vector<float> texcoords;  // [V', 2] with the model's uvs (vertices split at uv seams)
  const SkinnedMesh mesh = withTexcoords(model, makeSkinnedMesh(model, motion.betas), &texcoords);
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = o.generator;
  nlohmann::json asset_extras =
      o.extras_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(o.extras_json);
  asset_extras["fps"] = o.fps;  // glTF times are seconds; clients that count frames need it
  m.asset.extras = toValue(asset_extras);
  m.buffers.resize(1);
  tinygltf::Scene scene;
  scene.name = "MOJO prediction";
  scene.extras = toValue(nlohmann::json{{"fps", o.fps}});
  addBodyMesh(&m, mesh, texcoords);
  if (o.layout == GltfLayout::kAnimationPerSample)
    addAnimationPerSample(&m, model, mesh, motion, o, &scene);
  else
    addSamplesSideBySide(&m, model, mesh, motion, o, &scene);
  m.buffers[0].name = "data";
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&m, out, !o.binary, o.binary))
    return Error("gltf: tinygltf could not serialise the document");
  return out.str();
}

Status writeGltf(const std::string& path, const BodyModel& model, const GltfMotion& motion,
                 const GltfExportOptions& options) {
  GltfExportOptions o = options;
  // The file name says the container: .gltf = JSON with the buffer embedded, else GLB.
  const std::string ext = path.size() >= 5 ? path.substr(path.size() - 5) : "";
  o.binary = !(ext == ".gltf" || ext == ".GLTF");
  MOJO_ASSIGN_OR_RETURN(auto bytes, makeGltf(model, motion, o));
  return writeFileAtomic(path, bytes);
}

}  // namespace mojo::engine
