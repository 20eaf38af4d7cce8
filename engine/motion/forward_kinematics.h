// Forward kinematics: world positions and orientations of every joint of a clip.
// Positions are metres in the clip's world frame (its own up axis).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "engine/motion/clip.h"

namespace mojo::engine {

struct JointPose {
  Eigen::Quaterniond orientation;  // world rotation of the joint's frame
  Eigen::Vector3d position;        // metres
};

// World pose of every joint in one frame: [joints].
std::vector<JointPose> forwardKinematics(const Clip& clip, int frame);
// World positions of every joint in every frame: [frames * joints], row-major by frame.
std::vector<Eigen::Vector3d> worldPositions(const Clip& clip);

// Rotation that maps the clip's world frame to a Z-up frame (identity for Z-up clips; for
// Y-up: x -> x, y -> z, z -> -y, a +90 degree turn about X).
Eigen::Matrix3d toZUp(UpAxis up);

// The rest skeleton's joints that show the body's size: all of them, except the root when it has
// a single child (a "Reference" or "Root" joint above the hips whose child's OFFSET holds the
// take's position, not a bone: with it a skeleton can span hundreds of units).
std::vector<Eigen::Vector3d> restBodyPositions(const Skeleton& skeleton);

// Height of the rest skeleton (restBodyPositions), metres: its extent along the up axis, or, for
// a rest pose that is not upright (the up extent under 0.6 of the largest extent, e.g. a
// horizontal spine), the largest extent; *upright tells which.
double restHeight(const Clip& clip, bool* upright = nullptr);

}  // namespace mojo::engine
