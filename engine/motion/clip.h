// A motion clip: a skeleton and, per frame, the local rotation and translation of every joint.
// Lengths are metres; the clip keeps the up axis of its source (BVH/ASF: +Y, AMASS: +Z).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/motion/skeleton.h"

namespace mojo::engine {

enum class UpAxis { kY, kZ };

struct ClipSource {
  std::string path;
  std::string format;          // "bvh", "asf/amc"
  double header_fps = 0;       // the rate the file states
  std::string fps_origin;      // where fps came from: "header", "MANIFEST.csv", "CMU index", ...
  double unit_scale = 1.0;     // metres per file length unit
  std::string units;           // "cm (detected)", "CMU ASF units, 0.056444 m (detected)", ...
  int first_source_frame = 0;  // frame 0 of the clip is this frame of the file (after trims)
};

struct Clip {
  Skeleton skeleton;
  double fps = 0;  // true frames per second
  UpAxis up = UpAxis::kY;
  ClipSource source;
  // [frames * joints], row-major by frame: local rotation of joint j relative to its parent's
  // frame (identity = rest pose), and local translation (metres, parent frame: the rest offset
  // unless the joint has position channels).
  std::vector<Eigen::Quaterniond> rotations;
  std::vector<Eigen::Vector3d> translations;

  int numFrames() const;
  int numJoints() const { return skeleton.numJoints(); }
  double duration() const;  // seconds from the first to the last frame

  Eigen::Quaterniond& rotation(int frame, int joint) { return rotations[index(frame, joint)]; }
  const Eigen::Quaterniond& rotation(int frame, int joint) const {
    return rotations[index(frame, joint)];
  }
  Eigen::Vector3d& translation(int frame, int joint) { return translations[index(frame, joint)]; }
  const Eigen::Vector3d& translation(int frame, int joint) const {
    return translations[index(frame, joint)];
  }

  // Allocates `frames` frames of the rest pose.
  void resize(int frames);
  // Keeps frames [first, first + count).
  void keepFrames(int first, int count);
  // Checks sizes, finite values and unit quaternions; errors name the frame and joint.
  Status validate() const;

 private:
  std::size_t index(int frame, int joint) const {
    return static_cast<std::size_t>(frame) * skeleton.numJoints() + joint;
  }
};

}  // namespace mojo::engine
