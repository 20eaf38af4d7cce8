// A parametric body model with linear blend skinning (formats.md section 2): SMPL, SMPL-H, SMPL-X
// or the built-in open body, all held in the same arrays. Metres, model frame (Y up, +Z forward,
// +X = body left, feet at y = 0 in the template).
//
// Evaluation order: v_shaped = T + S beta; J = J_regressor v_shaped (before pose correctives);
// R_j = Rodrigues(theta_j); v_posed = v_shaped + P flatten(R_j - I)_{j >= 1}; forward kinematics
// with rel_j = J_j - J_parent(j); A_j = G_j [I | -J_j]; v = (sum_j w_vj A_j) [v_posed; 1] +
// translation. The global orientation (theta_0) rotates about the pelvis J_0, not the origin.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

enum class BodyKind { kSmpl, kSmplh, kSmplx, kBuiltin, kMakeHuman, kOther };
const char* bodyKindName(BodyKind kind);

// The raw arrays, row-major, as stored in the npz files.
struct BodyModelArrays {
  BodyKind kind = BodyKind::kOther;
  std::string name;                 // file name, "mojo-builtin" or "mojo-makehuman"
  int num_vertices = 0;             // V
  int num_joints = 0;               // J
  int num_shapes = 0;               // S (shape directions used; expression directions dropped)
  std::vector<double> v_template;   // [V, 3]
  std::vector<std::int32_t> faces;  // [F, 3]
  std::vector<double> shapedirs;    // [V, 3, S]
  std::vector<double> posedirs;     // [V, 3, 9 (J - 1)]; empty = no pose correctives
  std::vector<double> j_regressor;  // [J, V]
  std::vector<double> weights;      // [V, J]
  std::vector<int> parents;         // [J], -1 for the root
  std::vector<std::string> joint_names;
  // Hand PCA (SMPL-H/SMPL-X): [K, 45] components and [45] means per hand; empty without hands.
  std::vector<double> hands_components_left, hands_components_right;
  std::vector<double> hands_mean_left, hands_mean_right;
  // Texture coordinates (optional; "vt" and "ft" in the file, as in SMPL-X's uv files): uvs
  // [T, 2] (u, v with v up) and uv_faces [F, 3], the uv of each corner of faces.
  std::vector<double> uvs;
  std::vector<std::int32_t> uv_faces;
};

// Pose parameters: per-joint axis-angle (radians), joint 0 = global orientation.
struct BodyPose {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // metres, added last
  std::vector<double> axis_angles;                        // [J * 3]
  std::vector<double> betas;                              // [S] (missing entries are 0)
};

// Per-joint rotations as matrices: joint j's 3 axis-angle values <-> a rotation matrix.
void setJointRotation(BodyPose* pose, int joint, const Eigen::Matrix3d& rotation);
Eigen::Matrix3d jointRotation(const BodyPose& pose, int joint);

class BodyModel {
 public:
  // Validates every array's shape and the kinematic tree; errors name the array and the shape
  // expected.
  static Expected<BodyModel> fromArrays(BodyModelArrays arrays);

  const BodyModelArrays& arrays() const { return a_; }
  BodyKind kind() const { return a_.kind; }
  int numVertices() const { return a_.num_vertices; }
  int numJoints() const { return a_.num_joints; }
  int numShapes() const { return a_.num_shapes; }
  int numFaces() const { return static_cast<int>(a_.faces.size() / 3); }
  bool hasPoseCorrectives() const { return !a_.posedirs.empty(); }
  bool hasHandPca() const { return !a_.hands_mean_left.empty(); }
  bool hasUvs() const { return !a_.uv_faces.empty(); }
  int handPcaComponents() const;
  // First joint of each hand's 15 finger joints (SMPL-H 22/37, SMPL-X 25/40), -1 without hands.
  int leftHandFirstJoint() const { return left_hand_first_; }
  int rightHandFirstJoint() const { return right_hand_first_; }

  // A pose of all zeros: rest pose at the origin, mean shape.
  BodyPose restPose() const;
  // Axis-angles of one hand's 15 joints [45] from PCA coefficients (<= handPcaComponents()),
  // plus the hand mean unless flat_mean.
  Expected<std::vector<double>> handPoseFromPca(bool left, const std::vector<double>& coeffs,
                                                bool flat_mean = false) const;

  // Shaped rest joints J(beta): [J] metres.
  std::vector<Eigen::Vector3d> restJoints(const std::vector<double>& betas) const;

  struct Output {
    std::vector<Eigen::Vector3d> vertices;  // [V] or [ids.size()] for a subset
    std::vector<Eigen::Vector3d> joints;    // [J] posed joint positions
  };
  Expected<Output> evaluate(const BodyPose& pose) const;
  // Only the listed vertices (e.g. markers): the same numbers as evaluate() at a fraction of the
  // cost. ids must be in [0, V).
  Expected<Output> evaluateSubset(const BodyPose& pose, const std::vector<int>& ids) const;

  Status checkPose(const BodyPose& pose) const;

  // Precomputed for evaluation (public for the templated evaluator in body_model_eval.h).
  const std::vector<double>& jointTemplate() const { return joint_template_; }    // [J, 3]
  const std::vector<double>& jointShapedirs() const { return joint_shapedirs_; }  // [J, 3, S]
  // Non-zero skinning weights of vertex v: (joint, weight) pairs.
  const std::vector<std::pair<int, double>>& vertexWeights(int v) const {
    return sparse_weights_[v];
  }

 private:
  BodyModelArrays a_;
  std::vector<double> joint_template_, joint_shapedirs_;
  std::vector<std::vector<std::pair<int, double>>> sparse_weights_;
  int left_hand_first_ = -1, right_hand_first_ = -1;
};

}  // namespace mojo::engine
