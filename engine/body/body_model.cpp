#include "engine/body/body_model.h"

#include <cmath>
#include <set>

#include "engine/body/body_model_eval.h"
#include "engine/motion/amass_reader.h"
#include "engine/motion/rotation.h"

namespace mojo::engine {
namespace {

std::string shapeText(std::initializer_list<long> dims) {
  std::string s = "(";
  bool first = true;
  for (long d : dims) {
    s += (first ? "" : ", ") + std::to_string(d);
    first = false;
  }
  return s + ")";
}

std::vector<std::string> fingerNames(const std::string& side) {
  std::vector<std::string> out;
  for (const char* f : {"index", "middle", "pinky", "ring", "thumb"}) {
    for (int k = 1; k <= 3; ++k) out.push_back(side + "_" + f + std::to_string(k));
  }
  return out;
}

Error modelError(const BodyModelArrays& a, const std::string& what) {
  return Error(a.name + ": " + what);
}

// Array `key` holds `want` values (shape: its shape in words).
Status needSize(const BodyModelArrays& a, const char* key, std::size_t have, std::size_t want,
                const std::string& shape) {
  if (have != want) {
    return modelError(a, std::string("'") + key + "' must have shape " + shape + " (" +
                             std::to_string(want) + " values), found " + std::to_string(have) +
                             " values");
  }
  return Status::Ok();
}

// Every array's size against the counts V, J, S.
Status checkArraySizes(const BodyModelArrays& a) {
  const long V = a.num_vertices, J = a.num_joints, S = a.num_shapes;
  auto need = [&](const char* key, std::size_t have, std::size_t want, const std::string& shape) {
    return needSize(a, key, have, want, shape);
  };
  MOJO_RETURN_IF_ERROR(need("v_template", a.v_template.size(), 3 * V, shapeText({V, 3})));
  if (a.faces.size() % 3 != 0 || a.faces.empty())
    return modelError(a, "'f' must have shape (F, 3) with F > 0");
  MOJO_RETURN_IF_ERROR(need("shapedirs", a.shapedirs.size(), 3 * V * S, shapeText({V, 3, S})));
  if (!a.posedirs.empty()) {
    MOJO_RETURN_IF_ERROR(
        need("posedirs", a.posedirs.size(), 3 * V * 9 * (J - 1), shapeText({V, 3, 9 * (J - 1)})));
  }
  MOJO_RETURN_IF_ERROR(need("J_regressor", a.j_regressor.size(), J * V, shapeText({J, V})));
  MOJO_RETURN_IF_ERROR(need("weights", a.weights.size(), V * J, shapeText({V, J})));
  MOJO_RETURN_IF_ERROR(need("kintree_table", a.parents.size(), J, shapeText({2, J})));
  return Status::Ok();
}

// Face indices, the kinematic tree (one root, joint 0, parents before children), finite values
// and skinning weights (non-negative, each row summing to 1).
Status checkMeshAndSkin(const BodyModelArrays& a) {
  const long V = a.num_vertices, J = a.num_joints;
  for (std::int32_t f : a.faces) {
    if (f < 0 || f >= V)
      return modelError(a, "'f' holds vertex index " + std::to_string(f) + ", outside [0, " +
                               std::to_string(V) + ")");
  }
  if (a.parents[0] != -1) return modelError(a, "kintree_table: joint 0 must be the root");
  for (long j = 1; j < J; ++j) {
    if (a.parents[j] < 0 || a.parents[j] >= j) {
      return modelError(a, "kintree_table: joint " + std::to_string(j) + " has parent " +
                               std::to_string(a.parents[j]) + " (expected a joint before it)");
    }
  }
  for (const auto* arr : {&a.v_template, &a.shapedirs, &a.posedirs, &a.j_regressor, &a.weights}) {
    for (double x : *arr) {
      if (!std::isfinite(x)) return modelError(a, "an array holds a non-finite value");
    }
  }
  for (long v = 0; v < V; ++v) {
    double sum = 0;
    for (long j = 0; j < J; ++j) {
      double w = a.weights[v * J + j];
      if (w < -1e-6)
        return modelError(a, "'weights' row " + std::to_string(v) + " has a negative weight");
      sum += w;
    }
    if (std::abs(sum - 1.0) > 1e-3) {
      return modelError(a, "'weights' row " + std::to_string(v) + " sums to " +
                               std::to_string(sum) + ", expected 1");
    }
  }
  return Status::Ok();
}

// Texture coordinates (optional) and the hand PCA's shapes.
Status checkUvsAndHands(const BodyModelArrays& a) {
  if (!a.uv_faces.empty() || !a.uvs.empty()) {
    if (a.uvs.size() % 2 != 0 || a.uvs.empty())
      return modelError(a, "'vt' must have shape (T, 2) with T > 0");
    MOJO_RETURN_IF_ERROR(needSize(a, "ft", a.uv_faces.size(), a.faces.size(), "(F, 3) like 'f'"));
    const long T = static_cast<long>(a.uvs.size() / 2);
    for (std::int32_t t : a.uv_faces) {
      if (t < 0 || t >= T)
        return modelError(a, "'ft' holds uv index " + std::to_string(t) + ", outside [0, " +
                                 std::to_string(T) + ")");
    }
    for (double x : a.uvs) {
      if (!std::isfinite(x)) return modelError(a, "'vt' holds a non-finite value");
    }
  }
  for (const auto* comp : {&a.hands_components_left, &a.hands_components_right}) {
    if (!comp->empty() && comp->size() % 45 != 0)
      return modelError(a, "hands_components must have shape (K, 45)");
  }
  for (const auto* mean : {&a.hands_mean_left, &a.hands_mean_right}) {
    if (!mean->empty() && mean->size() != 45)
      return modelError(a, "hands_mean must have 45 values");
  }
  return Status::Ok();
}

// Without names: SMPL's, SMPL-H's or SMPL-X's by the joint count, else joint0, joint1, ...
std::vector<std::string> defaultJointNames(long J) {
  std::vector<std::string> names = smplBodyJointNames();
  if (J == 24) {
    names.push_back("left_hand"), names.push_back("right_hand");
  } else if (J == 52 || J == 55) {
    if (J == 55) {
      for (const char* n : {"jaw", "left_eye_smplhf", "right_eye_smplhf"}) names.push_back(n);
    }
    for (const auto& n : fingerNames("left")) names.push_back(n);
    for (const auto& n : fingerNames("right")) names.push_back(n);
  }
  if (static_cast<long>(names.size()) != J) {
    names.clear();
    for (long j = 0; j < J; ++j) names.push_back("joint" + std::to_string(j));
  }
  return names;
}

// An unnamed kind recognised by its joint and vertex counts.
BodyKind detectedKind(const BodyModelArrays& a) {
  const long V = a.num_vertices, J = a.num_joints;
  BodyKind kind = a.kind;
  if (kind == BodyKind::kOther) {
    if (J == 24 && V == 6890) kind = BodyKind::kSmpl;
    if (J == 52 && V == 6890) kind = BodyKind::kSmplh;
    if (J == 55 && V == 10475) kind = BodyKind::kSmplx;
  }
  return kind;
}

}  // namespace

void setJointRotation(BodyPose* pose, int joint, const Eigen::Matrix3d& rotation) {
  MOJO_CHECK(joint >= 0 && 3 * joint + 2 < static_cast<int>(pose->axis_angles.size()));
  Eigen::Vector3d aa = quaternionToAxisAngle(Eigen::Quaterniond(rotation));
  for (int k = 0; k < 3; ++k) pose->axis_angles[3 * joint + k] = aa[k];
}

Eigen::Matrix3d jointRotation(const BodyPose& pose, int joint) {
  MOJO_CHECK(joint >= 0 && 3 * joint + 2 < static_cast<int>(pose.axis_angles.size()));
  const double* a = pose.axis_angles.data() + 3 * joint;
  return axisAngleToQuaternion(Eigen::Vector3d(a[0], a[1], a[2])).toRotationMatrix();
}

const char* bodyKindName(BodyKind kind) {
  switch (kind) {
    case BodyKind::kSmpl:
      return "SMPL";
    case BodyKind::kSmplh:
      return "SMPL-H";
    case BodyKind::kSmplx:
      return "SMPL-X";
    case BodyKind::kBuiltin:
      return "MOJO built-in body";
    case BodyKind::kMakeHuman:
      return "MOJO MakeHuman body";
    case BodyKind::kOther:
      return "custom";
  }
  return "?";
}

Expected<BodyModel> BodyModel::fromArrays(BodyModelArrays a) {
  const long V = a.num_vertices, J = a.num_joints, S = a.num_shapes;
  if (V <= 0 || J <= 0) return modelError(a, "the model needs vertices and joints");
  if (S < 0) return modelError(a, "negative shape count");
  MOJO_RETURN_IF_ERROR(checkArraySizes(a));
  MOJO_RETURN_IF_ERROR(checkMeshAndSkin(a));
  MOJO_RETURN_IF_ERROR(checkUvsAndHands(a));
  if (a.joint_names.empty()) a.joint_names = defaultJointNames(J);
  if (static_cast<long>(a.joint_names.size()) != J)
    return modelError(a, "joint_names must name every joint");
  a.kind = detectedKind(a);

  BodyModel m;
  m.a_ = std::move(a);
  const BodyModelArrays& b = m.a_;
  // The joints' template [3 J] and shape directions [3 J, S] through the regressor.
  m.joint_template_.assign(3 * J, 0.0);
  m.joint_shapedirs_.assign(3 * J * S, 0.0);
  for (long j = 0; j < J; ++j) {
    for (long v = 0; v < V; ++v) {
      double r = b.j_regressor[j * V + v];
      if (r == 0.0) continue;
      for (int k = 0; k < 3; ++k) {
        m.joint_template_[3 * j + k] += r * b.v_template[3 * v + k];
        const double* sd = b.shapedirs.data() + (3 * v + k) * S;
        double* out = m.joint_shapedirs_.data() + (3 * j + k) * S;
        for (long s = 0; s < S; ++s) out[s] += r * sd[s];
      }
    }
  }
  m.sparse_weights_.resize(V);
  for (long v = 0; v < V; ++v) {
    for (long j = 0; j < J; ++j) {
      double w = b.weights[v * J + j];
      if (w != 0.0) m.sparse_weights_[v].emplace_back(static_cast<int>(j), w);
    }
  }
  // SMPL-H's hands: with hand PCA, or named as SMPL-H names them (the MakeHuman body).
  const bool smplh_names =
      J == 52 && b.joint_names[22] == "left_index1" && b.joint_names[37] == "right_index1";
  if (m.hasHandPca() || smplh_names) {
    if (J == 52) m.left_hand_first_ = 22, m.right_hand_first_ = 37;
    if (J == 55) m.left_hand_first_ = 25, m.right_hand_first_ = 40;
  }
  return m;
}

int BodyModel::handPcaComponents() const {
  return static_cast<int>(
      std::min(a_.hands_components_left.size(), a_.hands_components_right.size()) / 45);
}

BodyPose BodyModel::restPose() const {
  BodyPose p;
  p.axis_angles.assign(3 * numJoints(), 0.0);
  p.betas.assign(numShapes(), 0.0);
  return p;
}

Expected<std::vector<double>> BodyModel::handPoseFromPca(bool left,
                                                         const std::vector<double>& coeffs,
                                                         bool flat_mean) const {
  if (!hasHandPca()) return Error(a_.name + ": the model has no hand PCA (hands_components)");
  if (static_cast<int>(coeffs.size()) > handPcaComponents()) {
    return Error("hand PCA: " + std::to_string(coeffs.size()) + " coefficients, the model has " +
                 std::to_string(handPcaComponents()) + " components");
  }
  const auto& comp = left ? a_.hands_components_left : a_.hands_components_right;
  const auto& mean = left ? a_.hands_mean_left : a_.hands_mean_right;
  std::vector<double> out(45, 0.0);
  for (int k = 0; k < 45; ++k) {
    double v = flat_mean ? 0.0 : mean[k];
    for (std::size_t c = 0; c < coeffs.size(); ++c) v += coeffs[c] * comp[c * 45 + k];
    out[k] = v;
  }
  return out;
}

std::vector<Eigen::Vector3d> BodyModel::restJoints(const std::vector<double>& betas) const {
  std::vector<Eigen::Vector3d> out(numJoints());
  const int S = numShapes();
  const int nb = std::min<int>(S, static_cast<int>(betas.size()));
  for (int j = 0; j < numJoints(); ++j) {
    for (int k = 0; k < 3; ++k) {
      double v = joint_template_[3 * j + k];
      for (int s = 0; s < nb; ++s) v += joint_shapedirs_[(3 * j + k) * S + s] * betas[s];
      out[j][k] = v;
    }
  }
  return out;
}

Status BodyModel::checkPose(const BodyPose& pose) const {
  if (static_cast<int>(pose.axis_angles.size()) != 3 * numJoints()) {
    return Error("body pose: expected " + std::to_string(3 * numJoints()) + " axis-angle values (" +
                 std::to_string(numJoints()) + " joints), found " +
                 std::to_string(pose.axis_angles.size()));
  }
  if (static_cast<int>(pose.betas.size()) > numShapes()) {
    return Error("body pose: " + std::to_string(pose.betas.size()) + " betas, the model has " +
                 std::to_string(numShapes()) + " shape directions");
  }
  for (double v : pose.axis_angles) {
    if (!std::isfinite(v)) return Error("body pose: a joint rotation is not finite");
  }
  for (double v : pose.betas) {
    if (!std::isfinite(v)) return Error("body pose: a shape coefficient is not finite");
  }
  if (!pose.translation.allFinite()) return Error("body pose: the translation is not finite");
  return Status::Ok();
}

Expected<BodyModel::Output> BodyModel::evaluateSubset(const BodyPose& pose,
                                                      const std::vector<int>& ids) const {
  MOJO_RETURN_IF_ERROR(checkPose(pose));
  for (int id : ids) {
    if (id < 0 || id >= numVertices()) {
      return Error("vertex id " + std::to_string(id) + " outside [0, " +
                   std::to_string(numVertices()) + ")");
    }
  }
  std::vector<double> pts(3 * ids.size()), joints(3 * numJoints());
  evaluateBodyPoints<double>(*this, pose.translation.data(), pose.axis_angles.data(),
                             pose.betas.data(), static_cast<int>(pose.betas.size()), ids.data(),
                             static_cast<int>(ids.size()), pts.data(), joints.data());
  Output out;
  out.vertices.resize(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    out.vertices[i] = Eigen::Vector3d(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
  out.joints.resize(numJoints());
  for (int j = 0; j < numJoints(); ++j)
    out.joints[j] = Eigen::Vector3d(joints[3 * j], joints[3 * j + 1], joints[3 * j + 2]);
  return out;
}

Expected<BodyModel::Output> BodyModel::evaluate(const BodyPose& pose) const {
  std::vector<int> all(numVertices());
  for (int v = 0; v < numVertices(); ++v) all[v] = v;
  return evaluateSubset(pose, all);
}

}  // namespace mojo::engine
