#include "engine/export/body_clip.h"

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
  MOJO_RETURN_IF_ERROR(clip.skeleton.validate());
  clip.resize(static_cast<int>(poses.size()));
  for (int f = 0; f < static_cast<int>(poses.size()); ++f) {
    for (int j = 0; j < J; ++j) {
      clip.rotation(f, j) = Eigen::Quaterniond(jointRotation(poses[f], j));
      clip.translation(f, j) = a.parents[j] < 0 ? Eigen::Vector3d(rest[j] + poses[f].translation)
                                                : clip.skeleton.joint(j).offset;
    }
  }
  return clip;
}

}  // namespace mojo::engine
