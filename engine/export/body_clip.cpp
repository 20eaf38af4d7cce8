#include "engine/export/body_clip.h"

#include <algorithm>

namespace mojo::engine {

Expected<Clip> bodyPosesToClip(const BodyModel& model, const std::vector<double>& betas,
                               const std::vector<BodyPose>& poses, double fps) {
  if (poses.empty()) return Error("bodyPosesToClip: no frames");
  if (!(fps > 0)) return Error("bodyPosesToClip: fps must be > 0");
  const int J = model.numJoints();
  for (std::size_t f = 0; f < poses.size(); ++f) {
    if (static_cast<int>(poses[f].axis_angles.size()) != 3 * J)
      return Error("bodyPosesToClip: frame " + std::to_string(f) + " has " +
                   std::to_string(poses[f].axis_angles.size()) + " pose values, expected " +
                   std::to_string(3 * J));
  }
  const auto rest = model.restJoints(betas);
  const auto& a = model.arrays();
  Clip clip;
  clip.fps = fps;
  clip.up = UpAxis::kY;
  clip.source.format = "mojo body";
  clip.source.units = "m";
  for (int j = 0; j < J; ++j) {
    Joint joint;
    joint.name = j < static_cast<int>(a.joint_names.size()) && !a.joint_names[j].empty()
                     ? a.joint_names[j]
                     : "joint" + std::to_string(j);
    joint.parent = a.parents[j];
    joint.offset = joint.parent < 0 ? rest[j] : Eigen::Vector3d(rest[j] - rest[joint.parent]);
    if (joint.parent < 0)
      joint.channels = {Channel::kXPosition, Channel::kYPosition, Channel::kZPosition};
    joint.channels.insert(joint.channels.end(),
                          {Channel::kZRotation, Channel::kXRotation, Channel::kYRotation});
    clip.skeleton.addJoint(joint);
  }
  // An End Site after every leaf joint, half its bone further on (at least 2 cm), so that
  // readers give the leaf bones a length (Blender warns of zero-length bones otherwise).
  std::vector<int> children(J, 0);
  for (int j = 0; j < J; ++j)
    if (a.parents[j] >= 0) ++children[a.parents[j]];
  for (int j = 0; j < J; ++j) {
    if (children[j] > 0 || a.parents[j] < 0) continue;
    Eigen::Vector3d bone = rest[j] - rest[a.parents[j]];
    if (bone.norm() < 1e-6) bone = Eigen::Vector3d(0, 1, 0);
    Joint end;
    end.name = clip.skeleton.joint(j).name + "_end";
    end.parent = j;
    end.end_site = true;
    end.offset = bone * std::max(0.5, 0.02 / bone.norm());
    clip.skeleton.addJoint(end);
  }
  MOJO_RETURN_IF_ERROR(clip.skeleton.validate());
  clip.resize(static_cast<int>(poses.size()));
  for (int f = 0; f < static_cast<int>(poses.size()); ++f) {
    for (int j = 0; j < J; ++j) {
      clip.rotation(f, j) = Eigen::Quaterniond(jointRotation(poses[f], j));
      clip.translation(f, j) = a.parents[j] < 0 ? Eigen::Vector3d(rest[j] + poses[f].translation)
                                                : clip.skeleton.joint(j).offset;
    }
    for (int j = J; j < clip.numJoints(); ++j) {
      clip.rotation(f, j) = Eigen::Quaterniond::Identity();
      clip.translation(f, j) = clip.skeleton.joint(j).offset;
    }
  }
  return clip;
}

}  // namespace mojo::engine
