// Acclaim ASF (skeleton) / AMC (motion) reader, the native format of CMU and HDM05.
// Kinematics: G_b = G_parent * C_b * M_b * C_b^-1 with C_b from the bone's 'axis' and M_b the
// AMC dofs (rotations applied in the listed order: rx ry rz -> Rz Ry Rx). One clip joint per bone,
// placed at the bone's start (the end of its parent); leaf bones get an end site at their tip.
// Every joint is written back as BVH with Zrotation Yrotation Xrotation channels.
#pragma once

#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/motion/clip.h"
#include "engine/motion/motion_read_options.h"

namespace mojo::engine {

struct AsfBone {
  std::string name;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, rest world frame
  double length = 0;                                    // metres
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();   // C_b
  std::vector<std::string> dofs;                        // "rx", "ry", "rz", "tx", ... in order
  int parent = -1;                                      // bone index, -1 = root
};

struct AsfSkeleton {
  std::string name;
  double metres_per_unit = 0;
  bool degrees = true;
  std::vector<std::string> root_order;  // "TX", "TY", "TZ", "RX", "RY", "RZ" in AMC order
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  // metres
  Eigen::Matrix3d root_axis = Eigen::Matrix3d::Identity();
  std::vector<AsfBone> bones;  // parents before children
  int findBone(const std::string& name) const;
};

Expected<AsfSkeleton> parseAsf(const std::string& text, const std::string& name,
                               const MotionReadOptions& options = {});
Expected<AsfSkeleton> readAsf(const std::string& path, const MotionReadOptions& options = {});

// Parses AMC text against a skeleton; frame rate defaults to 120 (Acclaim files do not store it).
Expected<Clip> parseAmc(const std::string& text, const std::string& name, const AsfSkeleton& asf,
                        const MotionReadOptions& options = {});

// Reads an .amc file; the .asf comes from options.asf or is found beside it (findAsfFor).
Expected<Clip> readAmc(const std::string& path, const MotionReadOptions& options = {});

// The skeleton file for an AMC: same stem (x.asf), else the unique .asf in the folder whose stem
// is a prefix of the AMC's name (HDM_bd.asf for HDM_bd_kick_001_120.amc, 01.asf for 01_02.amc).
Expected<std::string> findAsfFor(const std::string& amc_path);

}  // namespace mojo::engine
