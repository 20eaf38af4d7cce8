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

std::vector<Eigen::Vector3d> restBodyPositions(const Skeleton& skeleton) {
  std::vector<Eigen::Vector3d> rest = skeleton.restPositions();
  int root_children = 0, root = -1;
  for (int j = 0; j < skeleton.numJoints(); ++j) {
    if (skeleton.joint(j).parent < 0) root = j;
    if (skeleton.joint(j).parent == 0) ++root_children;
  }
  if (root == 0 && root_children == 1 && rest.size() > 1) rest.erase(rest.begin());
  return rest;
}

double restHeight(const Clip& clip, bool* upright) {
  const int axis = clip.up == UpAxis::kY ? 1 : 2;
  const auto rest = restBodyPositions(clip.skeleton);
  Eigen::Vector3d lo = rest[0], hi = rest[0];
  for (const auto& p : rest) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d extent = hi - lo;
  const bool up = extent[axis] >= 0.6 * extent.maxCoeff();
  if (upright) *upright = up;
  return up ? extent[axis] : extent.maxCoeff();
}

}  // namespace mojo::engine
