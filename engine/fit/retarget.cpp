#include "engine/fit/retarget.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/fit/rigid_alignment.h"
#include "engine/motion/forward_kinematics.h"

namespace mojo::engine {

Status RetargetOptions::validate() const {
  if (shape_frames < 1 || shape_frames > 1000)
    return Error("retarget options: shape_frames must be 1 to 1000");
  if (shape_iterations < 1 || shape_iterations > 10000 || frame_iterations < 1 ||
      frame_iterations > 10000)
    return Error("retarget options: iterations must be 1 to 10000");
  if (!(pose_prior_weight >= 0) || !(shape_prior_weight >= 0))
    return Error("retarget options: prior weights must be >= 0");
  if (!(refit_error > 0)) return Error("retarget options: refit_error must be positive (metres)");
  return Status::Ok();
}

Expected<RetargetTargets> retargetTargets(const Clip& clip, const BodyModel& model) {
  RetargetTargets out;
  MOJO_ASSIGN_OR_RETURN(out.pairs, bodyCorrespondence(clip.skeleton, model, &out.family));
  // Body frame: Y up. Z-up clips are turned to Y up first.
  const Eigen::Matrix3d to_y_up = clip.up == UpAxis::kZ
                                      ? Eigen::Matrix3d(toZUp(UpAxis::kY).transpose())
                                      : Eigen::Matrix3d::Identity();
  out.frames.resize(clip.numFrames());
  for (int f = 0; f < clip.numFrames(); ++f) {
    auto pose = forwardKinematics(clip, f);
    for (const auto& p : out.pairs) {
      const Eigen::Vector3d v = to_y_up * pose[p.skeleton_joint].position;
      if (!v.allFinite())
        return Error("frame " + std::to_string(f) + ": a joint position is not finite");
      out.frames[f].push_back(v);
    }
  }
  return out;
}

std::string skeletonSignature(const Skeleton& skeleton) {
  std::string s;
  char buf[96];
  for (const auto& j : skeleton.joints()) {
    std::snprintf(buf, sizeof buf, "|%d:%.4f,%.4f,%.4f", j.parent, j.offset.x(), j.offset.y(),
                  j.offset.z());
    s += j.name + buf;
  }
  return s;
}

BodyPose alignedRestPose(const BodyModel& model, const std::vector<JointCorrespondence>& pairs,
                         const std::vector<Eigen::Vector3d>& targets,
                         const std::vector<double>& betas) {
  BodyPose pose = model.restPose();
  for (std::size_t s = 0; s < betas.size() && s < pose.betas.size(); ++s) pose.betas[s] = betas[s];
  const auto rest = model.restJoints(pose.betas);
  // Torso and hips: pelvis, hips, spine joints, neck, head, shoulders (arms).
  static const bool kTorso[22] = {true,  true, true,  true,  false, false, true, false,
                                  false, true, false, false, true,  true,  true, true,
                                  true,  true, false, false, false, false};
  std::vector<Eigen::Vector3d> a, b;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const int j = pairs[c].body_joint;
    if (j >= 0 && j < 22 && kTorso[j]) a.push_back(rest[j]), b.push_back(targets[c]);
  }
  if (a.size() < 3) {
    for (std::size_t c = 0; c < pairs.size(); ++c)
      a.push_back(rest[pairs[c].body_joint]), b.push_back(targets[c]);
  }
  alignRigidly(a, b, rest[0], &pose);
  return pose;
}

Expected<std::vector<double>> fitRetargetShape(const BodyModel& model,
                                               const std::vector<const RetargetTargets*>& clips,
                                               const RetargetOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  if (clips.empty()) return Error("shape fit: no clips");
  long total = 0;
  for (const auto* c : clips) total += static_cast<long>(c->frames.size());
  if (total == 0) return Error("shape fit: the clips have no frames");
  for (const auto* c : clips) {
    if (c->pairs.size() != clips[0]->pairs.size())
      return Error("shape fit: the clips must share one skeleton");
  }
  // Frames spread evenly over the concatenation of the clips.
  const long n = std::min<long>(total, options.shape_frames);
  std::vector<std::vector<Eigen::Vector3d>> window;
  std::vector<BodyPose> init;
  for (long k = 0; k < n; ++k) {
    long g = n == 1 ? 0 : k * (total - 1) / (n - 1);
    for (const auto* c : clips) {
      if (g < static_cast<long>(c->frames.size())) {
        window.push_back(c->frames[g]);
        init.push_back(alignedRestPose(model, c->pairs, c->frames[g], {}));
        break;
      }
      g -= static_cast<long>(c->frames.size());
    }
  }
  JointFitOptions o;
  o.max_iterations = options.shape_iterations;
  o.pose_prior_weight = options.pose_prior_weight;
  o.shape_prior_weight = options.shape_prior_weight;
  MOJO_ASSIGN_OR_RETURN(auto fit, fitJointsWindow(model, clips[0]->pairs, window, init, o));
  return fit.betas;
}

Expected<RetargetResult> retargetFrames(const BodyModel& model, const RetargetTargets& targets,
                                        const std::vector<double>& betas,
                                        const RetargetOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  if (targets.frames.empty()) return Error("retarget: the clip has no frames");
  JointFitOptions o;
  o.fit_shape = false;
  o.betas = betas;
  o.max_iterations = options.frame_iterations;
  o.pose_prior_weight = options.pose_prior_weight;
  RetargetResult result;
  result.betas = betas;
  result.betas.resize(model.numShapes(), 0.0);
  for (std::size_t f = 0; f < targets.frames.size(); ++f) {
    const auto& frame = targets.frames[f];
    const BodyPose aligned = alignedRestPose(model, targets.pairs, frame, result.betas);
    const BodyPose& start = result.poses.empty() ? aligned : result.poses.back();
    auto fit = fitJointsFrame(model, targets.pairs, frame, start, o);
    if (!fit.ok()) return Error("frame " + std::to_string(f) + ": " + fit.error().message());
    if (!result.poses.empty() && fit->mean_error > options.refit_error) {
      auto again = fitJointsFrame(model, targets.pairs, frame, aligned, o);
      if (again.ok() && again->mean_error < fit->mean_error) fit = std::move(again);
      ++result.refits;
    }
    result.poses.push_back(fit->poses[0]);
    result.joint_errors.insert(result.joint_errors.end(), fit->joint_errors.begin(),
                               fit->joint_errors.end());
  }
  std::vector<double> sorted = result.joint_errors;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double e : sorted) sum += e;
  result.mean_error = sum / sorted.size();
  result.p95_error = sorted[(sorted.size() - 1) * 95 / 100];
  result.max_error = sorted.back();
  return result;
}

}  // namespace mojo::engine
