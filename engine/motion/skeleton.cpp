#include "engine/motion/skeleton.h"

#include <set>

#include "engine/io/text_parser.h"

namespace mojo::engine {

const char* channelName(Channel c) {
  switch (c) {
    case Channel::kXPosition:
      return "Xposition";
    case Channel::kYPosition:
      return "Yposition";
    case Channel::kZPosition:
      return "Zposition";
    case Channel::kXRotation:
      return "Xrotation";
    case Channel::kYRotation:
      return "Yrotation";
    case Channel::kZRotation:
      return "Zrotation";
  }
  return "?";
}

bool isRotation(Channel c) {
  return c == Channel::kXRotation || c == Channel::kYRotation || c == Channel::kZRotation;
}

int channelAxis(Channel c) {
  switch (c) {
    case Channel::kXPosition:
    case Channel::kXRotation:
      return 0;
    case Channel::kYPosition:
    case Channel::kYRotation:
      return 1;
    default:
      return 2;
  }
}

int Skeleton::addJoint(Joint joint) {
  MOJO_CHECK(joint.parent >= -1 && joint.parent < numJoints());
  joints_.push_back(std::move(joint));
  return numJoints() - 1;
}

int Skeleton::find(const std::string& name) const {
  for (int i = 0; i < numJoints(); ++i) {
    if (joints_[i].name == name) return i;
  }
  for (int i = 0; i < numJoints(); ++i) {
    if (iequals(joints_[i].name, name)) return i;
  }
  return -1;
}

std::vector<int> Skeleton::children(int joint) const {
  std::vector<int> out;
  for (int i = 0; i < numJoints(); ++i) {
    if (joints_[i].parent == joint) out.push_back(i);
  }
  return out;
}

int Skeleton::numArticulated() const {
  int n = 0;
  for (const Joint& j : joints_) n += j.end_site ? 0 : 1;
  return n;
}

int Skeleton::numChannels() const {
  int n = 0;
  for (const Joint& j : joints_) n += static_cast<int>(j.channels.size());
  return n;
}

std::vector<Eigen::Vector3d> Skeleton::restPositions() const {
  std::vector<Eigen::Vector3d> out(joints_.size());
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    int p = joints_[i].parent;
    out[i] = (p < 0 ? Eigen::Vector3d::Zero() : out[p]) + joints_[i].offset;
  }
  return out;
}

Status Skeleton::validate() const {
  if (joints_.empty()) return Error("skeleton has no joints");
  std::set<std::string> names;
  for (int i = 0; i < numJoints(); ++i) {
    const Joint& j = joints_[i];
    if (j.name.empty()) return Error("joint " + std::to_string(i) + " has no name");
    if (!j.end_site && !names.insert(j.name).second) {
      return Error("joint name '" + j.name + "' is used twice");
    }
    if (j.parent >= i || (i > 0 && j.parent < 0)) {
      return Error("joint '" + j.name + "' has an invalid parent (one root, parents first)");
    }
    if (!j.offset.allFinite()) return Error("joint '" + j.name + "' has a non-finite offset");
  }
  return Status::Ok();
}

}  // namespace mojo::engine
