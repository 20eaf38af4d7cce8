// The canonical frame of a MOJO window (docs/method.md section 2), from its first frame:
// x = the horizontal part of (right hip - left hip), normalised; z = up; y = z x x (the body
// faces +y); origin = the pelvis at frame 0 projected onto the ground plane z = ground, so
// canonical heights are heights above the ground. canonical = rotation * (world - origin), world
// being Z up, metres.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

struct CanonicalFrame {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // rows: the canonical axes in world
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();        // world, metres (z = the ground)

  Eigen::Vector3d toCanonical(const Eigen::Vector3d& world) const {
    return rotation * (world - origin);
  }
  Eigen::Vector3d toWorld(const Eigen::Vector3d& canonical) const {
    return rotation.transpose() * canonical + origin;
  }
};

// From the world (Z up) positions of the pelvis and the hips at a window's first frame. Fails
// when the hips are (nearly) vertically above each other.
Expected<CanonicalFrame> canonicalFrameFromHips(const Eigen::Vector3d& pelvis,
                                                const Eigen::Vector3d& left_hip,
                                                const Eigen::Vector3d& right_hip,
                                                double ground = 0.0);

// The body model frame (Y up) to the Z-up world of the canonical frame: (x, y, z) -> (x, -z, y).
Eigen::Matrix3d yUpToZUp();

}  // namespace mojo::engine
