#include "engine/body/body_mirror.h"

#include <Eigen/Geometry>
#include <map>

namespace mojo::engine {
namespace {

// The name with its side swapped, or "" when the name carries no side.
std::string swappedSide(const std::string& n) {
  const std::pair<const char*, const char*> prefixes[] = {
      {"left_", "right_"}, {"Left", "Right"}, {"left", "right"}, {"l_", "r_"}, {"L_", "R_"}};
  for (const auto& [a, b] : prefixes) {
    const std::string sa(a), sb(b);
    if (n.rfind(sa, 0) == 0) return sb + n.substr(sa.size());
    if (n.rfind(sb, 0) == 0) return sa + n.substr(sb.size());
  }
  return "";
}

}  // namespace

Expected<std::vector<int>> mirrorJointMap(const BodyModel& model) {
  const auto& names = model.arrays().joint_names;
  const int J = model.numJoints();
  if (static_cast<int>(names.size()) != J)
    return Error("mirroring: the body model has no joint names");
  std::map<std::string, int> index;
  for (int j = 0; j < J; ++j) index[names[j]] = j;
  std::vector<int> out(J);
  for (int j = 0; j < J; ++j) {
    const std::string other = swappedSide(names[j]);
    if (other.empty()) {
      out[j] = j;
      continue;
    }
    auto it = index.find(other);
    if (it == index.end())
      return Error("mirroring: joint '" + names[j] + "' has no counterpart '" + other + "'");
    out[j] = it->second;
  }
  return out;
}

BodyPose mirrorPose(const BodyModel& model, const std::vector<int>& counterpart,
                    const BodyPose& pose) {
  const int J = model.numJoints();
  BodyPose out = pose;
  for (int j = 1; j < J; ++j) {
    const int src = counterpart[j];
    out.axis_angles[3 * j] = pose.axis_angles[3 * src];
    out.axis_angles[3 * j + 1] = -pose.axis_angles[3 * src + 1];
    out.axis_angles[3 * j + 2] = -pose.axis_angles[3 * src + 2];
  }
  // Global: S R S is the rotation with the axis-angle (a, -b, -c) as well.
  out.axis_angles[0] = pose.axis_angles[0];
  out.axis_angles[1] = -pose.axis_angles[1];
  out.axis_angles[2] = -pose.axis_angles[2];
  // Pelvis P = J0 + t (the global orientation turns about J0); mirrored P' = S P.
  const Eigen::Vector3d j0 = model.restJoints(pose.betas)[0];
  Eigen::Vector3d p = j0 + pose.translation;
  p.x() = -p.x();
  out.translation = p - j0;
  return out;
}

}  // namespace mojo::engine
