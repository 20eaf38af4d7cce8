// AMASS motion files (.npz): SMPL-H release (poses (T,156), mocap_framerate) and SMPL-X release
// (poses (T,165), mocap_frame_rate, surface_model_type). World is Z-up, metres.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/body/smpl_skeleton.h"  // the 22 body joints the clips hold
#include "engine/io/error.h"
#include "engine/io/npz.h"
#include "engine/motion/clip.h"

namespace mojo::engine {

struct AmassMotion {
  std::string path;
  std::string model_type;  // "smplh" or "smplx"
  std::string gender;      // "male", "female", "neutral" or "" when absent
  double fps = 0;
  int num_frames = 0;
  int pose_dims = 0;               // 156 (SMPL-H) or 165 (SMPL-X)
  std::vector<double> poses;       // [T, pose_dims] axis-angle, radians
  std::vector<double> trans;       // [T, 3] metres
  std::vector<double> betas;       // shape coefficients
  std::vector<std::string> notes;  // skipped members and other remarks

  // Axis-angle of SMPL joint j (0 = global orientation, 1..21 body) at frame f.
  Eigen::Vector3d jointAxisAngle(int frame, int joint) const;
};

// Error text of a shape-only file (AMASS shape.npz), so callers can skip it with a note.
extern const char kAmassShapeOnly[];

Expected<AmassMotion> readAmass(const std::string& path);
Expected<AmassMotion> parseAmass(const NpzFile& npz);

// A clip of the 22 body joints. `rest_joints` are the body model's joints for this motion's
// betas in the model's rest frame (Y-up; at least 22). Global orientation rotates about the
// pelvis, so the root translation is trans + rest_joints[0].
Expected<Clip> amassToClip(const AmassMotion& motion,
                           const std::vector<Eigen::Vector3d>& rest_joints);

}  // namespace mojo::engine
