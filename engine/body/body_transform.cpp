#include "engine/body/body_transform.h"

#include <Eigen/Geometry>

namespace mojo::engine {

BodyPose movedRigidly(const BodyPose& pose, const Eigen::Vector3d& rest_pelvis,
                      const Eigen::Matrix3d& A, const Eigen::Vector3d& b) {
  BodyPose out = pose;
  out.translation = A * (rest_pelvis + pose.translation) + b - rest_pelvis;
  if (out.axis_angles.size() >= 3) setJointRotation(&out, 0, A * jointRotation(pose, 0));
  return out;
}

}  // namespace mojo::engine
