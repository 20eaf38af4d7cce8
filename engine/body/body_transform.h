// Moving a posed body rigidly: x' = A x + b for every point of the body (model frame, metres),
// as the root's rotation and the translation express it. The root turns about the shaped rest
// pelvis J0(beta), and the translation is added last, so the world pelvis J0 + t moves to
// A (J0 + t) + b: t' = A (J0 + t) + b - J0, root' = A root.
#pragma once

#include <Eigen/Core>

#include "engine/body/body_model.h"

namespace mojo::engine {

// `rest_pelvis`: model.restJoints(pose's betas)[0]. A must be a rotation.
BodyPose movedRigidly(const BodyPose& pose, const Eigen::Vector3d& rest_pelvis,
                      const Eigen::Matrix3d& A, const Eigen::Vector3d& b);

}  // namespace mojo::engine
