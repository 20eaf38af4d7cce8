// A synthetic walking clip on a skeleton made from the built-in body's own joints (SMPL joint
// names, so retargeting matches it exactly): the pelvis walks along a heading with swinging legs
// and arms. Used by the retargeting and dataset tests; the tests make it themselves.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "engine/body/body_model.h"
#include "engine/motion/amass_reader.h"
#include "engine/motion/clip.h"

namespace mojo::test {

// Local axis-angles [22 * 3] of the walk at time t (seconds); the global yaw is `heading`.
inline std::vector<double> walkPose(double t, double heading) {
  std::vector<double> p(66, 0.0);
  const double w = 2 * M_PI * 0.9 * t;
  // The body model frame is Y up: yaw about +y. Legs flex about x.
  p[1] = heading;
  p[3 * 1] = 0.45 * std::sin(w), p[3 * 2] = -0.45 * std::sin(w);                      // hips
  p[3 * 4] = 0.5 * (1 + std::cos(w)), p[3 * 5] = 0.5 * (1 - std::cos(w));             // knees
  p[3 * 16 + 2] = -1.2, p[3 * 17 + 2] = 1.2;                                          // arms down
  p[3 * 16 + 1] = 0.3 * std::sin(w), p[3 * 17 + 1] = 0.3 * std::sin(w);               // arm swing
  p[3 * 18 + 1] = -0.4 - 0.2 * std::sin(w), p[3 * 19 + 1] = 0.4 - 0.2 * std::sin(w);  // elbows
  p[3 * 3] = 0.05 * std::sin(2 * w), p[3 * 12] = -0.1;
  return p;
}

// `seconds` of walking at `fps`, as a Y-up skeleton clip in metres, on the skeleton of the
// body's shape `betas` (empty: the mean shape).
inline engine::Clip walkingClip(const engine::BodyModel& model, double seconds, double fps,
                                double heading = 0.7, const std::vector<double>& betas = {}) {
  using namespace engine;
  const auto rest = model.restJoints(betas);
  const auto& names = smplBodyJointNames();
  const auto& parents = smplBodyParents();
  Clip clip;
  for (int j = 0; j < 22; ++j) {
    Joint joint;
    joint.name = names[j];
    joint.parent = parents[j];
    joint.offset = parents[j] < 0 ? rest[0] : Eigen::Vector3d(rest[j] - rest[parents[j]]);
    if (parents[j] < 0)
      joint.channels = {Channel::kXPosition, Channel::kYPosition, Channel::kZPosition,
                        Channel::kZRotation, Channel::kXRotation, Channel::kYRotation};
    else
      joint.channels = {Channel::kZRotation, Channel::kXRotation, Channel::kYRotation};
    clip.skeleton.addJoint(joint);
  }
  clip.fps = fps;
  clip.up = UpAxis::kY;
  clip.source.format = "bvh";
  const int frames = static_cast<int>(seconds * fps) + 1;
  clip.resize(frames);
  const Eigen::Vector3d forward(std::sin(heading), 0, std::cos(heading));
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    const auto pose = walkPose(t, heading);
    for (int j = 0; j < 22; ++j) {
      const Eigen::Vector3d aa(pose[3 * j], pose[3 * j + 1], pose[3 * j + 2]);
      clip.rotation(f, j) = aa.norm() < 1e-12
                                ? Eigen::Quaterniond::Identity()
                                : Eigen::Quaterniond(Eigen::AngleAxisd(aa.norm(), aa.normalized()));
    }
    clip.translation(f, 0) = rest[0] + 1.2 * t * forward +
                             Eigen::Vector3d(0.3, 0.02 * std::sin(4 * M_PI * 0.9 * t), -0.5);
  }
  return clip;
}

}  // namespace mojo::test
