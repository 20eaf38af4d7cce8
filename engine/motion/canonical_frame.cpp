#include "engine/motion/canonical_frame.h"

#include <Eigen/Geometry>
#include <cmath>

namespace mojo::engine {

Expected<CanonicalFrame> canonicalFrameFromHips(const Eigen::Vector3d& pelvis,
                                                const Eigen::Vector3d& left_hip,
                                                const Eigen::Vector3d& right_hip, double ground) {
  if (!pelvis.allFinite() || !left_hip.allFinite() || !right_hip.allFinite())
    return Error("canonical frame: the pelvis or a hip is not finite");
  Eigen::Vector3d x = right_hip - left_hip;
  x.z() = 0;
  if (x.norm() < 1e-4)
    return Error("canonical frame: the hips are vertically aligned (no horizontal direction)");
  x.normalize();
  const Eigen::Vector3d z(0, 0, 1);
  const Eigen::Vector3d y = z.cross(x);
  CanonicalFrame frame;
  frame.rotation.row(0) = x;
  frame.rotation.row(1) = y;
  frame.rotation.row(2) = z;
  if (!std::isfinite(ground)) return Error("canonical frame: the ground height is not finite");
  frame.origin = Eigen::Vector3d(pelvis.x(), pelvis.y(), ground);
  return frame;
}

Eigen::Matrix3d yUpToZUp() {
  Eigen::Matrix3d m;
  m << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;
  return m;
}

}  // namespace mojo::engine
