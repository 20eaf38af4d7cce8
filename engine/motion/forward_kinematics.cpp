#include "engine/motion/forward_kinematics.h"

namespace mojo::engine {

std::vector<JointPose> forwardKinematics(const Clip& clip, int frame) {
  const Skeleton& s = clip.skeleton;
  std::vector<JointPose> out(s.numJoints());
  for (int j = 0; j < s.numJoints(); ++j) {
    int p = s.joint(j).parent;
    const Eigen::Quaterniond& r = clip.rotation(frame, j);
    const Eigen::Vector3d& t = clip.translation(frame, j);
    if (p < 0) {
      out[j] = {r, t};
    } else {
      out[j].position = out[p].position + out[p].orientation * t;
      out[j].orientation = out[p].orientation * r;
    }
  }
  return out;
}

std::vector<Eigen::Vector3d> worldPositions(const Clip& clip) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(clip.numFrames()) * clip.numJoints());
  for (int f = 0; f < clip.numFrames(); ++f) {
    for (const JointPose& p : forwardKinematics(clip, f)) out.push_back(p.position);
  }
  return out;
}

Eigen::Matrix3d toZUp(UpAxis up) {
  if (up == UpAxis::kZ) return Eigen::Matrix3d::Identity();
  Eigen::Matrix3d m;
  m << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;
  return m;
}

double restHeight(const Clip& clip) {
  int axis = clip.up == UpAxis::kY ? 1 : 2;
  auto rest = clip.skeleton.restPositions();
  double lo = rest[0][axis], hi = rest[0][axis];
  for (const auto& p : rest) lo = std::min(lo, p[axis]), hi = std::max(hi, p[axis]);
  return hi - lo;
}

}  // namespace mojo::engine
