#include "engine/motion/amass_reader.h"

#include <cmath>

#include "engine/body/smpl_skeleton.h"
#include "engine/motion/rotation.h"

namespace mojo::engine {

const char kAmassShapeOnly[] = "shape-only file (AMASS shape.npz: betas without motion)";

Eigen::Vector3d AmassMotion::jointAxisAngle(int frame, int joint) const {
  const double* p = poses.data() + static_cast<std::size_t>(frame) * pose_dims + 3 * joint;
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

Expected<AmassMotion> parseAmass(const NpzFile& npz) {
  const std::string& name = npz.name();
  auto bad = [&](const std::string& why) { return fileError(name, 0, why); };
  AmassMotion m;
  m.path = name;
  m.notes = npz.skipped();
  if (!npz.has("poses")) {
    if (npz.has("betas")) return bad(kAmassShapeOnly);
    return bad("not an AMASS motion: no 'poses' array");
  }
  MOJO_ASSIGN_OR_RETURN(NpyArray poses, npz.get("poses"));
  if (!poses.isNumeric() || poses.shape.size() != 2) {
    return bad("'poses' must be a numeric (T, 156) or (T, 165) array, found " +
               poses.shapeString());
  }
  m.num_frames = static_cast<int>(poses.shape[0]);
  m.pose_dims = static_cast<int>(poses.shape[1]);
  if (m.pose_dims != 156 && m.pose_dims != 165 && m.pose_dims != 72) {
    return bad("'poses' has " + std::to_string(m.pose_dims) +
               " columns; expected 156 (SMPL-H), 165 (SMPL-X) or 72 (SMPL)");
  }
  m.model_type = m.pose_dims == 165 ? "smplx" : m.pose_dims == 156 ? "smplh" : "smpl";
  if (const NpyArray* t = npz.find("surface_model_type");
      t && t->isString() && !t->toStrings().empty()) {
    m.model_type = t->toStrings()[0];
  }
  m.poses = poses.toDoubles();

  MOJO_ASSIGN_OR_RETURN(NpyArray trans, npz.get("trans"));
  if (!trans.isNumeric() || trans.shape.size() != 2 || trans.shape[1] != 3 ||
      trans.shape[0] != poses.shape[0]) {
    return bad("'trans' must be (" + std::to_string(m.num_frames) + ", 3), found " +
               trans.shapeString());
  }
  m.trans = trans.toDoubles();
  if (const NpyArray* b = npz.find("betas"); b && b->isNumeric()) m.betas = b->toDoubles();

  const NpyArray* rate = npz.find("mocap_framerate");
  if (!rate) rate = npz.find("mocap_frame_rate");
  if (!rate || !rate->isNumeric() || rate->size() != 1) {
    return bad(
        "no frame rate: expected a scalar 'mocap_framerate' (SMPL-H) or 'mocap_frame_rate' "
        "(SMPL-X)");
  }
  m.fps = rate->toDoubles()[0];
  if (!(m.fps > 0) || !std::isfinite(m.fps) || m.fps > 10000) {
    return bad("frame rate must be in (0, 10000], found " + std::to_string(m.fps));
  }
  if (const NpyArray* g = npz.find("gender"); g) {
    if (g->isString() && !g->toStrings().empty()) m.gender = g->toStrings()[0];
  } else {
    m.notes.push_back("no 'gender' array");
  }
  for (std::size_t i = 0; i < m.poses.size(); ++i) {
    if (!std::isfinite(m.poses[i])) {
      return bad("'poses' has a non-finite value at frame " + std::to_string(i / m.pose_dims) +
                 ", column " + std::to_string(i % m.pose_dims));
    }
  }
  for (std::size_t i = 0; i < m.trans.size(); ++i) {
    if (!std::isfinite(m.trans[i])) {
      return bad("'trans' has a non-finite value at frame " + std::to_string(i / 3));
    }
  }
  return m;
}

Expected<AmassMotion> readAmass(const std::string& path) {
  MOJO_ASSIGN_OR_RETURN(NpzFile npz, NpzFile::read(path));
  return parseAmass(npz);
}

Expected<Clip> amassToClip(const AmassMotion& motion, const std::vector<Eigen::Vector3d>& rest) {
  if (rest.size() < kBodyJoints) return Error("amassToClip: need at least 22 rest joints");
  const auto& names = smplBodyJointNames();
  const auto& parents = smplBodyParents();
  Clip clip;
  for (int j = 0; j < kBodyJoints; ++j) {
    Joint joint;
    joint.name = names[j];
    joint.parent = parents[j];
    joint.offset = parents[j] < 0 ? rest[0] : Eigen::Vector3d(rest[j] - rest[parents[j]]);
    if (j == 0) {
      joint.channels = {Channel::kXPosition, Channel::kYPosition, Channel::kZPosition,
                        Channel::kZRotation, Channel::kYRotation, Channel::kXRotation};
    } else {
      joint.channels = {Channel::kZRotation, Channel::kYRotation, Channel::kXRotation};
    }
    clip.skeleton.addJoint(joint);
  }
  clip.fps = motion.fps;
  clip.up = UpAxis::kZ;
  clip.source.path = motion.path;
  clip.source.format = "amass";
  clip.source.header_fps = motion.fps;
  clip.source.fps_origin = "mocap_framerate";
  clip.source.unit_scale = 1.0;
  clip.source.units = "m";
  clip.resize(motion.num_frames);
  for (int f = 0; f < motion.num_frames; ++f) {
    for (int j = 0; j < kBodyJoints; ++j)
      clip.rotation(f, j) = axisAngleToQuaternion(motion.jointAxisAngle(f, j));
    const double* t = motion.trans.data() + 3 * f;
    clip.translation(f, 0) = Eigen::Vector3d(t[0], t[1], t[2]) + rest[0];
  }
  return clip;
}

}  // namespace mojo::engine
