// Turning an exported prediction to a standard placement: the body of a reference frame (the
// last observed frame, or the first future frame without a history) faces +Z with its pelvis
// above the origin; every frame of the history and of every sample is turned about the vertical
// (Y) axis and moved by the same rigid motion, so the futures keep their relation to the history.
// Heights are kept. Model frame: metres, Y up, +Z forward at rest.
#pragma once

#include <Eigen/Core>

#include "engine/body/body_model.h"
#include "engine/export/gltf_writer.h"
#include "engine/io/error.h"

namespace mojo::engine {

// The rigid motion: p -> rotation * (p - pivot) + (0, pivot.y, 0), pivot the reference pelvis.
struct FacingTransform {
  double heading =
      0;  // radians: the reference body's facing direction, atan2(forward.x, forward.z)
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();         // the reference frame's pelvis, metres
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // about +Y by -heading
};

// The transform that makes `reference` face +Z above the origin (the shape from reference.betas).
FacingTransform facingTransform(const BodyModel& model, const BodyPose& reference);

// `pose` moved by the transform: the global orientation turned, the translation set so that
// the pelvis lands at the moved point.
BodyPose applyFacing(const BodyModel& model, const FacingTransform& t, const BodyPose& pose);

// Every frame of `motion` (history and samples) by the transform of its reference frame. Fails
// when the motion has no frames or a frame's pose has the wrong size.
Status faceForward(const BodyModel& model, GltfMotion* motion);

}  // namespace mojo::engine
