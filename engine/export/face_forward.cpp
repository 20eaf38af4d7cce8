#include "engine/export/face_forward.h"

#include <cmath>

namespace mojo::engine {

FacingTransform facingTransform(const BodyModel& model, const BodyPose& reference) {
  FacingTransform t;
  const Eigen::Vector3d rest_pelvis = model.restJoints(reference.betas)[0];
  t.pivot = rest_pelvis + reference.translation;
  // The body faces +Z at rest: its forward is the global orientation applied to +Z.
  const Eigen::Vector3d forward = jointRotation(reference, 0) * Eigen::Vector3d::UnitZ();
  t.heading = std::hypot(forward.x(), forward.z()) > 1e-9 ? std::atan2(forward.x(), forward.z())
                                                          : 0.0;  // facing straight up or down
  t.rotation = Eigen::AngleAxisd(-t.heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return t;
}

BodyPose applyFacing(const BodyModel& model, const FacingTransform& t, const BodyPose& pose) {
  BodyPose out = pose;
  setJointRotation(&out, 0, t.rotation * jointRotation(pose, 0));
  const Eigen::Vector3d rest_pelvis = model.restJoints(pose.betas)[0];
  const Eigen::Vector3d pelvis = rest_pelvis + pose.translation;
  const Eigen::Vector3d moved =
      t.rotation * (pelvis - t.pivot) + Eigen::Vector3d(0, t.pivot.y(), 0);
  out.translation = moved - rest_pelvis;
  return out;
}

Status faceForward(const BodyModel& model, GltfMotion* motion) {
  const BodyPose* reference = !motion->history.empty() ? &motion->history.back()
                              : !motion->samples.empty() && !motion->samples[0].empty()
                                  ? &motion->samples[0][0]
                                  : nullptr;
  if (!reference) return Error("face forward: the motion has no frames");
  const std::size_t values = 3 * static_cast<std::size_t>(model.numJoints());
  auto check = [&](const BodyPose& p) {
    return p.axis_angles.size() == values
               ? Status()
               : Error("face forward: a pose has " + std::to_string(p.axis_angles.size()) +
                       " values, expected " + std::to_string(values));
  };
  MOJO_RETURN_IF_ERROR(check(*reference));
  const FacingTransform t = facingTransform(model, *reference);
  for (auto& p : motion->history) {
    MOJO_RETURN_IF_ERROR(check(p));
    p = applyFacing(model, t, p);
  }
  for (auto& sample : motion->samples)
    for (auto& p : sample) {
      MOJO_RETURN_IF_ERROR(check(p));
      p = applyFacing(model, t, p);
    }
  return Status();
}

}  // namespace mojo::engine
