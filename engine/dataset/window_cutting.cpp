#include "engine/dataset/window_cutting.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/body/body_mirror.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/motion/canonical_frame.h"

namespace mojo::engine::dataset {
namespace {

// One copy (original or mirrored) of a clip's retargeted frames in the world (Z up, metres).
struct CopyFrames {
  std::vector<std::vector<Eigen::Vector3d>> points;  // [F][markers of every layout]
  std::vector<std::vector<Eigen::Vector3d>> joints;  // [F][22]
  std::vector<BodyPose> poses;                       // [F]
};

Expected<CopyFrames> evaluateCopy(const BodyModel& model, const std::vector<BodyPose>& fitted,
                                  const std::vector<int>& ids, const std::vector<int>* mirror_map,
                                  bool mirrored) {
  const int F = static_cast<int>(fitted.size());
  const Eigen::Matrix3d z_up = yUpToZUp();
  CopyFrames c;
  c.points.resize(F);
  c.joints.resize(F);
  c.poses.resize(F);
  for (int f = 0; f < F; ++f) {
    c.poses[f] = !mirrored ? fitted[f] : mirrorPose(model, *mirror_map, fitted[f]);
    MOJO_ASSIGN_OR_RETURN(auto out, model.evaluateSubset(c.poses[f], ids));
    for (auto& v : out.vertices) c.points[f].push_back(z_up * v);
    for (int j = 0; j < kBodyJoints; ++j) c.joints[f].push_back(z_up * out.joints[j]);
  }
  return c;
}

// The fitted frames (on the body `own`) on the body `betas`: the same joint rotations, the root's
// path (world position of the pelvis, model frame) scaled by the ratio of the two bodies' pelvis
// heights above their soles in the rest pose, so a longer-legged body takes longer strides at the
// same cadence instead of sliding its feet. The caller grounds the result (clipGround).
Expected<std::vector<BodyPose>> onShape(const BodyModel& model, const std::vector<BodyPose>& fitted,
                                        const std::vector<double>& own,
                                        const std::vector<double>& betas) {
  if (fitted.empty()) return std::vector<BodyPose>{};
  // Pelvis height above the lowest rest vertex (metres) and the rest pelvis, model frame (Y up).
  auto pelvis = [&](const std::vector<double>& b, Eigen::Vector3d* root) -> Expected<double> {
    BodyPose rest = model.restPose();
    rest.betas = b;
    MOJO_ASSIGN_OR_RETURN(auto body, model.evaluate(rest));
    double lowest = 1e9;
    for (const auto& v : body.vertices) lowest = std::min(lowest, v.y());
    *root = model.restJoints(b)[0];
    return root->y() - lowest;
  };
  Eigen::Vector3d own_root, new_root;
  MOJO_ASSIGN_OR_RETURN(const double own_height, pelvis(own, &own_root));
  MOJO_ASSIGN_OR_RETURN(const double new_height, pelvis(betas, &new_root));
  if (!(own_height > 0.1 && new_height > 0.1))
    return Error("shape copy: a body's pelvis is not above its soles");
  const double scale = new_height / own_height;
  std::vector<BodyPose> out = fitted;
  for (auto& pose : out) {
    pose.betas = betas;
    // World pelvis = rest pelvis + translation ("added last").
    pose.translation = scale * (own_root + pose.translation) - new_root;
  }
  return out;
}

// The clip's floor (world z, metres): with ground "clip", a low percentile of the per-frame
// lowest marker (robust to a frame or two of glitches below the floor); else 0.
double clipGround(const PrepareOptions& options, const CopyFrames& c) {
  if (options.ground != "clip") return 0;
  const int F = static_cast<int>(c.points.size());
  std::vector<double> lowest(F);
  for (int f = 0; f < F; ++f) {
    lowest[f] = 1e9;
    for (const auto& p : c.points[f]) lowest[f] = std::min(lowest[f], p.z());
  }
  std::sort(lowest.begin(), lowest.end());
  return lowest[static_cast<std::size_t>(0.02 * (F - 1))];
}

// The whole copy at the dataset rate, ground at z = 0, and its glitch frames (the same limits
// as the windows').
SequenceWork makeSequence(const PrepareOptions& options, const PrepareInputs& in,
                          const CopyFrames& c, double ground, bool mirrored, int shape = 0) {
  const auto& p = c.points;
  const int F = static_cast<int>(p.size());
  SequenceWork q;
  q.mirrored = mirrored;
  q.shape = shape;
  q.markers.resize(in.layouts.size());
  q.glitch.assign(F, 0);
  const Eigen::Vector3d up_ground(0, 0, ground);
  for (int f = 0; f < F; ++f) {
    std::size_t offset = 0;
    for (std::size_t l = 0; l < in.layouts.size(); ++l) {
      for (int m = 0; m < in.layouts[l]->size(); ++m) {
        const Eigen::Vector3d x = p[f][offset + m] - up_ground;
        q.markers[l].insert(q.markers[l].end(), {float(x.x()), float(x.y()), float(x.z())});
      }
      offset += in.layouts[l]->size();
    }
    for (int j = 0; j < kBodyJoints; ++j) {
      const Eigen::Vector3d x = c.joints[f][j] - up_ground;
      q.joints.insert(q.joints.end(), {float(x.x()), float(x.y()), float(x.z())});
    }
    for (std::size_t k = 0; k < p[f].size(); ++k) {
      if (f > 0 && (p[f][k] - p[f - 1][k]).norm() > options.max_marker_jump) q.glitch[f] = 1;
      if (f > 1 && (p[f][k] - 2 * p[f - 1][k] + p[f - 2][k]).norm() > options.max_marker_accel)
        q.glitch[f] = 1;
    }
  }
  return q;
}

// The window of T frames from `start`, in the canonical frame of its first frame, with its
// largest marker jump and second difference; *glitched: either is above its limit (compared
// before rounding to float).
Expected<WindowData> cutWindow(const PrepareOptions& options, const PrepareInputs& in,
                               const CopyFrames& c, const ClipWork& w, int start, bool mirrored,
                               bool* glitched) {
  const auto& p = c.points;
  const int T = options.windowFrames();
  const int J = in.model->numJoints();
  WindowData win;
  win.start = start;
  win.mirrored = mirrored;
  MOJO_ASSIGN_OR_RETURN(win.frame, canonicalFrameFromHips(c.joints[start][0], c.joints[start][1],
                                                          c.joints[start][2], w.ground));
  const double scale = w.source_fps / options.fps;
  win.source_first = w.first_source_frame + static_cast<int>(std::lround(start * scale));
  const int covered = std::min(start + T, static_cast<int>(p.size())) - 1;
  win.source_last = w.first_source_frame + static_cast<int>(std::lround(covered * scale));
  win.markers.resize(in.layouts.size());
  double max_jump = 0, max_accel = 0;
  const int last = static_cast<int>(p.size()) - 1;
  for (int t = 0; t < T; ++t) {
    const int f = std::min(start + t, last);  // partial futures hold the last recorded frame
    std::size_t offset = 0;
    for (std::size_t l = 0; l < in.layouts.size(); ++l) {
      for (int m = 0; m < in.layouts[l]->size(); ++m) {
        const Eigen::Vector3d x = win.frame.toCanonical(p[f][offset + m]);
        win.markers[l].insert(win.markers[l].end(), {float(x.x()), float(x.y()), float(x.z())});
        const std::size_t k = offset + m;
        if (t > 0 && f == start + t) max_jump = std::max(max_jump, (p[f][k] - p[f - 1][k]).norm());
        if (t > 1 && f == start + t)
          max_accel = std::max(max_accel, (p[f][k] - 2 * p[f - 1][k] + p[f - 2][k]).norm());
      }
      offset += in.layouts[l]->size();
    }
    for (int j = 0; j < kBodyJoints; ++j) {
      const Eigen::Vector3d x = win.frame.toCanonical(c.joints[f][j]);
      win.joints.insert(win.joints.end(), {float(x.x()), float(x.y()), float(x.z())});
    }
    for (int k = 0; k < 3; ++k) win.trans.push_back(float(c.poses[f].translation[k]));
    for (int k = 0; k < 3 * J; ++k) win.poses.push_back(float(c.poses[f].axis_angles[k]));
  }
  win.max_jump = float(max_jump);
  win.max_accel = float(max_accel);
  *glitched = max_jump > options.max_marker_jump || max_accel > options.max_marker_accel;
  return win;
}

}  // namespace

Status makeWindows(const PrepareOptions& options, const PrepareInputs& in,
                   const std::vector<int>& ids, const std::vector<int>* mirror_map, ClipWork* w) {
  const int F = static_cast<int>(w->fit.poses.size());
  const int T = options.windowFrames();
  for (int copy = 0; copy < (mirror_map ? 2 : 1); ++copy) {
    const bool mirrored = copy == 1;
    MOJO_ASSIGN_OR_RETURN(CopyFrames c,
                          evaluateCopy(*in.model, w->fit.poses, ids, mirror_map, mirrored));
    if (!mirrored) w->ground = clipGround(options, c);
    if (options.sequences)
      w->sequences.push_back(makeSequence(options, in, c, w->ground, mirrored));
    // With partial futures the last window's history ends on the clip's last frame.
    const int reach = options.partial_futures ? options.past_frames : T;
    for (int start = 0; start + reach <= F; start += options.windowStride()) {
      bool glitched = false;
      MOJO_ASSIGN_OR_RETURN(WindowData win,
                            cutWindow(options, in, c, *w, start, mirrored, &glitched));
      if (glitched) {
        ++w->dropped_windows;
        w->largest_dropped_jump = std::max(w->largest_dropped_jump, win.max_jump);
        continue;
      }
      w->windows.push_back(std::move(win));
    }
  }
  return Status::Ok();
}

Status makeShapeCopies(const PrepareOptions& options, const PrepareInputs& in,
                       const std::vector<int>& ids, const std::vector<int>* mirror_map,
                       ClipWork* w) {
  for (std::size_t k = 0; options.sequences && k < w->copy_shapes.size(); ++k) {
    MOJO_ASSIGN_OR_RETURN(const std::vector<BodyPose> poses,
                          onShape(*in.model, w->fit.poses, w->fit.betas, w->copy_shapes[k]));
    double ground = 0;  // of the unmirrored copy, as the clip's own mirrored copy shares its
    for (int copy = 0; copy < (mirror_map ? 2 : 1); ++copy) {
      MOJO_ASSIGN_OR_RETURN(CopyFrames c,
                            evaluateCopy(*in.model, poses, ids, mirror_map, copy == 1));
      if (copy == 0) ground = clipGround(options, c);
      w->sequences.push_back(
          makeSequence(options, in, c, ground, copy == 1, static_cast<int>(k) + 1));
    }
  }
  return Status::Ok();
}

}  // namespace mojo::engine::dataset
