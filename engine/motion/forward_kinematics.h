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

// Height of the rest skeleton along its up axis (max minus min joint height), metres.
double restHeight(const Clip& clip);

}  // namespace mojo::engine
