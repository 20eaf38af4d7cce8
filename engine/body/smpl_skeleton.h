// The 22 SMPL body joints that every body model of MOJO Studio starts with (SMPL, SMPL-H,
// SMPL-X, the built-in and the MakeHuman bodies: joints 0..21, in this order), and that datasets,
// joints models and metrics measure: their number, values per frame, names, parents and the
// indices the code names.
#pragma once

#include <string>
#include <vector>

namespace mojo::engine {

inline constexpr int kBodyJoints = 22;                    // joints 0..21 of every body model
inline constexpr int kBodyJointValues = 3 * kBodyJoints;  // 66: x, y, z per joint

// SMPL order (formats.md section 2).
enum SmplJoint : int {
  kPelvis = 0,
  kLeftHip,
  kRightHip,
  kSpine1,
  kLeftKnee,
  kRightKnee,
  kSpine2,
  kLeftAnkle,
  kRightAnkle,
  kSpine3,
  kLeftFoot,
  kRightFoot,
  kNeck,
  kLeftCollar,
  kRightCollar,
  kHead,
  kLeftShoulder,
  kRightShoulder,
  kLeftElbow,
  kRightElbow,
  kLeftWrist,
  kRightWrist,
};
static_assert(kRightWrist + 1 == kBodyJoints, "the 22 SMPL body joints");

// "pelvis", "left_hip", ... "right_wrist" [22], and each joint's parent (-1 for the pelvis).
const std::vector<std::string>& smplBodyJointNames();
const std::vector<int>& smplBodyParents();

}  // namespace mojo::engine
