// A joint hierarchy: names, parents (parents come before children), rest offsets and the BVH
// channel layout of each joint. Offsets are metres, in the parent's frame at rest.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

enum class Channel { kXPosition, kYPosition, kZPosition, kXRotation, kYRotation, kZRotation };

const char* channelName(Channel c);  // "Xposition", ...
bool isRotation(Channel c);
int channelAxis(Channel c);  // 0, 1, 2

struct Joint {
  std::string name;
  int parent = -1;                                   // -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // metres, parent frame, rest pose
  std::vector<Channel> channels;                     // in file order; empty for end sites
  bool end_site = false;                             // a BVH End Site: no rotation of its own
};

class Skeleton {
 public:
  // Appends a joint; its parent must already exist (or be -1 for the root). Returns its index.
  int addJoint(Joint joint);

  int numJoints() const { return static_cast<int>(joints_.size()); }
  const Joint& joint(int i) const { return joints_[i]; }
  Joint& mutableJoint(int i) { return joints_[i]; }
  const std::vector<Joint>& joints() const { return joints_; }

  // Index of the joint named `name` (exact match first, then case-insensitive), or -1.
  int find(const std::string& name) const;
  std::vector<int> children(int joint) const;
  // Number of joints that are not end sites.
  int numArticulated() const;
  int numChannels() const;

  // World positions of every joint in the rest pose (all rotations identity, root at origin).
  std::vector<Eigen::Vector3d> restPositions() const;

  // Checks names (non-empty, unique), parents (before children), finite offsets.
  Status validate() const;

 private:
  std::vector<Joint> joints_;
};

}  // namespace mojo::engine
