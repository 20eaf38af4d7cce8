// A body model's mesh prepared for skinning elsewhere (GPU vertex shaders, glTF skins): the shaped
// rest mesh of one set of betas with at most four (joint, weight) influences per vertex, and the
// per-joint skinning transforms of a pose. Metres, body model frame (Y up).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/body/body_model.h"

namespace mojo::engine {

struct SkinnedMesh {
  int num_vertices = 0, num_joints = 0;
  std::vector<float> positions;        // [V, 3] shaped rest pose v_shaped(beta), no correctives
  std::vector<float> normals;          // [V, 3] unit, area-weighted over the faces
  std::vector<std::uint32_t> indices;  // [F, 3] counter-clockwise seen from outside
  std::vector<std::uint16_t> joints;   // [V, 4] influence joints (unused slots: 0 with weight 0)
  std::vector<float> weights;          // [V, 4] the four largest weights, renormalised to sum 1
  // Where some vertex has more than four influences (the MakeHuman body: up to 6): all of them,
  // [V, 8], largest first, the model's own weights (summing to 1 over the 8; unused slots 0 with
  // weight 0), for consumers that carry 8 (glTF's JOINTS_1 / WEIGHTS_1). Empty otherwise.
  std::vector<std::uint16_t> joints8;
  std::vector<float> weights8;
  std::vector<Eigen::Vector3d> rest_joints;  // [J] J(beta)
  std::vector<int> parents;                  // [J]
};

// The shaped rest mesh (pose correctives are not included: the built-in body has none).
SkinnedMesh makeSkinnedMesh(const BodyModel& model, const std::vector<double>& betas);

// Skinning transforms A_j = G_j [I | -J_j] of a pose, translation included: a rest vertex v
// skinned by joint j lands at A_j v. [J] row-major 3x4 each ([J * 12] floats).
std::vector<float> skinningTransforms(const BodyModel& model, const BodyPose& pose);

// World transforms G_j (rotation and joint position, translation included) of a pose, [J].
std::vector<Eigen::Affine3d> jointWorldTransforms(const BodyModel& model, const BodyPose& pose);

// The same skinning transforms from world transforms already computed and the rest joints J(beta)
// they were computed with (callers that need both avoid a second forward kinematics).
std::vector<float> skinningTransforms(const std::vector<Eigen::Affine3d>& world,
                                      const std::vector<Eigen::Vector3d>& rest_joints);

}  // namespace mojo::engine
