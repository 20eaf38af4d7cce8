#include "engine/body/smpl_skeleton.h"

namespace mojo::engine {

const std::vector<std::string>& smplBodyJointNames() {
  static const std::vector<std::string> kNames = {
      "pelvis",     "left_hip",    "right_hip",    "spine1",     "left_knee",     "right_knee",
      "spine2",     "left_ankle",  "right_ankle",  "spine3",     "left_foot",     "right_foot",
      "neck",       "left_collar", "right_collar", "head",       "left_shoulder", "right_shoulder",
      "left_elbow", "right_elbow", "left_wrist",   "right_wrist"};
  return kNames;
}

const std::vector<int>& smplBodyParents() {
  static const std::vector<int> kParents = {-1, 0, 0, 0, 1,  2,  3,  4,  5,  6,  7,
                                            8,  9, 9, 9, 12, 13, 14, 16, 17, 18, 19};
  return kParents;
}

}  // namespace mojo::engine
