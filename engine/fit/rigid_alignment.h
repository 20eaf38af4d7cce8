// Rigid alignment of a body to targets, for cold starts of the fits: the rotation and
// translation that best map `rest` points onto `targets` (Kabsch, least squares, no reflection),
// written into a pose as its global orientation (which turns about `pivot`, the pelvis joint) and
// translation.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/body/body_model.h"

namespace mojo::engine {

// rest and targets: the same number (>= 3) of corresponding points, metres.
void alignRigidly(const std::vector<Eigen::Vector3d>& rest,
                  const std::vector<Eigen::Vector3d>& targets, const Eigen::Vector3d& pivot,
                  BodyPose* pose);

}  // namespace mojo::engine
