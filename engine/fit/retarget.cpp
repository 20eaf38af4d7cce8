#include "engine/fit/retarget.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "engine/body/smpl_skeleton.h"
#include "engine/fit/rigid_alignment.h"
#include "engine/motion/forward_kinematics.h"
#include "engine/motion/rotation.h"

namespace mojo::engine {

Status RetargetOptions::validate() const {
  if (shape_frames < 1 || shape_frames > 1000)
    return Error("retarget options: shape_frames must be 1 to 1000");
  if (shape_iterations < 1 || shape_iterations > 10000 || frame_iterations < 1 ||
      frame_iterations > 10000)
    return Error("retarget options: iterations must be 1 to 10000");
  if (!(pose_prior_weight >= 0) || !(shape_prior_weight >= 0) || !(spine_prior_weight >= 0))
    return Error("retarget options: prior weights must be >= 0");
  if (!(spine_limit >= 0 && spine_limit <= 3.2))
    return Error("retarget options: spine_limit must be 0 to pi radians");
  if (!(spine_angle_limit >= 0 && spine_angle_limit <= 3.2))
    return Error("retarget options: spine_angle_limit must be 0 to pi radians");
  if (!(refit_error > 0)) return Error("retarget options: refit_error must be positive (metres)");
  return Status::Ok();
}

namespace {

// The skeleton joint matched to body joint b, or -1.
int matched(const std::vector<JointCorrespondence>& pairs, int b) {
  for (const auto& p : pairs) {
    if (p.body_joint == b && !p.spine_point) return p.skeleton_joint;
  }
  return -1;
}

// Length of the skeleton's chain from `from` (an ancestor) down to `to`, or -1.
double chainLength(const Skeleton& s, int from, int to) {
  double length = 0;
  for (int j = to; j != from; j = s.joint(j).parent) {
    if (j < 0) return -1;
    length += s.joint(j).offset.norm();
  }
  return length;
}

// See RetargetTargets: the factor for the skeleton's torso (1 when a length is missing).
double torsoScale(const Skeleton& s, const std::vector<JointCorrespondence>& pairs,
                  const BodyModel& model) {
  const int pelvis = matched(pairs, 0), head = matched(pairs, 15);
  const int hip = matched(pairs, 1), ankle = matched(pairs, 7);
  if (pelvis < 0 || head < 0 || hip < 0 || ankle < 0) return 1;
  const double torso = chainLength(s, pelvis, head), leg = chainLength(s, hip, ankle);
  if (!(torso > 0) || !(leg > 0)) return 1;
  const auto J = model.restJoints({});
  double body_torso = 0;
  const int chain[] = {0, 3, 6, 9, 12, 15};
  for (int i = 1; i < 6; ++i) body_torso += (J[chain[i]] - J[chain[i - 1]]).norm();
  const double body_leg = (J[1] - J[4]).norm() + (J[4] - J[7]).norm();
  return std::clamp((body_torso / body_leg) / (torso / leg), 0.6, 1.7);
}

}  // namespace

const char* retargetBoneGroupName(int group) {
  static const char* kNames[kRetargetBoneGroups] = {"torso",  "upper arms", "forearms",
                                                    "thighs", "shanks",     "hip width"};
  return group >= 0 && group < kRetargetBoneGroups ? kNames[group] : "?";
}

void RetargetTargets::setScales(const std::vector<double>& s) {
  scales = s;
  frames.resize(unscaled.size());
  for (std::size_t f = 0; f < unscaled.size(); ++f) {
    frames[f].resize(unscaled[f].size());
    for (std::size_t c = 0; c < unscaled[f].size(); ++c) {
      frames[f][c] = unscaled[f][c];
      for (int g = 0; g < kRetargetBoneGroups; ++g) frames[f][c] += (s[g] - 1) * parts[f][c][g];
    }
  }
}

Expected<RetargetTargets> retargetTargets(const Clip& clip, const BodyModel& model) {
  RetargetTargets out;
  MOJO_ASSIGN_OR_RETURN(out.pairs, bodyCorrespondence(clip.skeleton, model, &out.family));
  const Skeleton& s = clip.skeleton;
  // The bone group of each skeleton joint's offset (its bone from the parent), -1 for none.
  std::vector<int> group(s.numJoints(), -1);
  const int pelvis = matched(out.pairs, 0), head = matched(out.pairs, 15);
  if (pelvis >= 0 && head >= 0 && chainLength(s, pelvis, head) > 0) {
    std::vector<bool> chain(s.numJoints(), false);
    for (int j = head; j != pelvis; j = s.joint(j).parent) chain[j] = true;
    for (int j = 0; j < s.numJoints(); ++j) {
      const int p = s.joint(j).parent;
      if (chain[j] || (p >= 0 && chain[p] && p != head)) group[j] = kTorsoBones;
    }
  }
  // Limb bones: every joint from a matched child up to (not including) its matched parent.
  const int segments[][3] = {{16, 18, kUpperArms}, {17, 19, kUpperArms}, {18, 20, kForearms},
                             {19, 21, kForearms},  {1, 4, kThighs},      {2, 5, kThighs},
                             {4, 7, kShanks},      {5, 8, kShanks},      {0, 1, kHipWidth},
                             {0, 2, kHipWidth}};
  for (const auto& [from, to, g] : segments) {
    const int a = matched(out.pairs, from), b = matched(out.pairs, to);
    if (a < 0 || b < 0 || chainLength(s, a, b) < 0) continue;
    for (int j = b; j != a; j = s.joint(j).parent) {
      if (group[j] < 0) group[j] = g;
    }
  }
  // Body frame: Y up. Z-up clips are turned to Y up first.
  const Eigen::Matrix3d to_y_up = clip.up == UpAxis::kZ
                                      ? Eigen::Matrix3d(toZUp(UpAxis::kY).transpose())
                                      : Eigen::Matrix3d::Identity();
  const int F = clip.numFrames(), C = static_cast<int>(out.pairs.size());
  out.unscaled.assign(F, {});
  out.source_spine_bend.assign(F, 0.0);
  out.parts.assign(F, std::vector<std::vector<Eigen::Vector3d>>(
                          C, std::vector<Eigen::Vector3d>(kRetargetBoneGroups)));
  // part[j][g]: the displacement of joint j by the group-g bones among its ancestors.
  std::vector<std::array<Eigen::Vector3d, kRetargetBoneGroups>> part(s.numJoints());
  for (int f = 0; f < F; ++f) {
    auto pose = forwardKinematics(clip, f);
    for (int j = 0; j < s.numJoints(); ++j) {
      const int p = s.joint(j).parent;
      for (int g = 0; g < kRetargetBoneGroups; ++g)
        part[j][g] = p < 0 ? Eigen::Vector3d::Zero() : part[p][g];
      if (p >= 0 && group[j] >= 0)
        part[j][group[j]] += pose[p].orientation * clip.translation(f, j);
    }
    if (pelvis >= 0 && head >= 0) {
      Eigen::Quaterniond bend =
          pose[pelvis].orientation.conjugate() * pose[s.joint(head).parent].orientation;
      out.source_spine_bend[f] = rotationAngle(bend) * 180 / 3.14159265358979323846;
    }
    for (int c = 0; c < C; ++c) {
      const int j = out.pairs[c].skeleton_joint;
      const Eigen::Vector3d v = to_y_up * pose[j].position;
      if (!v.allFinite())
        return Error("frame " + std::to_string(f) + ": a joint position is not finite");
      out.unscaled[f].push_back(v);
      for (int g = 0; g < kRetargetBoneGroups; ++g) out.parts[f][c][g] = to_y_up * part[j][g];
    }
  }
  std::vector<double> scales(kRetargetBoneGroups, 1.0);
  scales[kTorsoBones] = torsoScale(s, out.pairs, model);
  out.setScales(scales);
  return out;
}

std::string skeletonSignature(const Skeleton& skeleton) {
  // Bone lengths to the millimetre; the root's offset is left out (some files store the take's
  // start position there) and so are bone directions (rest poses differ between exports).
  std::string s;
  char buf[64];
  for (const auto& j : skeleton.joints()) {
    const double length = j.parent < 0 ? 0.0 : j.offset.norm();
    std::snprintf(buf, sizeof buf, "|%d:%.3f", j.parent, length);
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
  static const bool kTorso[kBodyJoints] = {true,  true, true,  true,  false, false, true, false,
                                           false, true, false, false, true,  true,  true, true,
                                           true,  true, false, false, false, false};
  std::vector<Eigen::Vector3d> a, b;
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const int j = pairs[c].body_joint;
    if (j >= 0 && j < kBodyJoints && kTorso[j])
      a.push_back(correspondencePoint(pairs[c], rest)), b.push_back(targets[c]);
  }
  if (a.size() < 3) {
    for (std::size_t c = 0; c < pairs.size(); ++c)
      a.push_back(correspondencePoint(pairs[c], rest)), b.push_back(targets[c]);
  }
  alignRigidly(a, b, rest[0], &pose);
  return pose;
}

namespace {

// The shape fit of fitRetargetShape; *mean_error (if given) receives its mean joint residual.
// With `deltas`, the bone-group scales are fitted too (starting at the clips' scales; the
// frames' unscaled positions and parts are used) and *deltas receives scale - 1 per group.
Expected<std::vector<double>> fitShapeWindow(const BodyModel& model,
                                             const std::vector<const RetargetTargets*>& clips,
                                             const RetargetOptions& options, double* mean_error,
                                             std::vector<double>* deltas = nullptr) {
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
  ScaledTargets scaled;
  scaled.prior_weight = options.scale_prior_weight;
  for (long k = 0; k < n; ++k) {
    long g = n == 1 ? 0 : k * (total - 1) / (n - 1);
    for (const auto* c : clips) {
      if (g < static_cast<long>(c->frames.size())) {
        const bool has_parts = g < static_cast<long>(c->parts.size());
        window.push_back(deltas && has_parts ? c->unscaled[g] : c->frames[g]);
        if (deltas && has_parts) scaled.parts.push_back(c->parts[g]);
        init.push_back(alignedRestPose(model, c->pairs, c->frames[g], {}));
        break;
      }
      g -= static_cast<long>(c->frames.size());
    }
  }
  const bool fit_scales = deltas && scaled.parts.size() == window.size();
  if (fit_scales) {
    for (double x : clips[0]->scales) scaled.start.push_back(x - 1);
  }
  JointFitOptions o;
  o.max_iterations = options.shape_iterations;
  o.pose_prior_weight = options.pose_prior_weight;
  o.spine_prior_weight = options.spine_prior_weight;
  o.spine_limit = options.spine_limit;
  o.shape_prior_weight = options.shape_prior_weight;
  MOJO_ASSIGN_OR_RETURN(auto fit, fitJointsWindow(model, clips[0]->pairs, window, init, o,
                                                  fit_scales ? &scaled : nullptr));
  if (mean_error) *mean_error = fit.mean_error;
  if (deltas) *deltas = fit_scales ? fit.scale_deltas : std::vector<double>();
  return fit.betas;
}

}  // namespace

Expected<std::vector<double>> fitRetargetShape(const BodyModel& model,
                                               const std::vector<const RetargetTargets*>& clips,
                                               const RetargetOptions& options) {
  return fitShapeWindow(model, clips, options, nullptr);
}

Expected<RetargetShape> fitRetargetShapeAndScales(const BodyModel& model,
                                                  const std::vector<RetargetTargets*>& clips,
                                                  const RetargetOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  if (clips.empty()) return Error("retarget: no clips for the shape fit");
  std::vector<const RetargetTargets*> view(clips.begin(), clips.end());
  RetargetShape out;
  std::vector<double> deltas;
  MOJO_ASSIGN_OR_RETURN(out.betas, fitShapeWindow(model, view, options, &out.mean_error, &deltas));
  out.scales.assign(kRetargetBoneGroups, 1.0);
  for (int g = 0; g < kRetargetBoneGroups && g < static_cast<int>(deltas.size()); ++g)
    out.scales[g] = 1 + deltas[g];
  for (auto* c : clips) c->setScales(out.scales);
  return out;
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
  o.spine_prior_weight = options.spine_prior_weight;
  o.spine_limit = options.spine_limit;
  RetargetResult result;
  result.betas = betas;
  result.betas.resize(model.numShapes(), 0.0);
  for (std::size_t f = 0; f < targets.frames.size(); ++f) {
    const auto& frame = targets.frames[f];
    const BodyPose aligned = alignedRestPose(model, targets.pairs, frame, result.betas);
    const BodyPose& start = result.poses.empty() ? aligned : result.poses.back();
    const bool source_bends =
        f < targets.source_spine_bend.size() && targets.source_spine_bend[f] >= 35;
    o.spine_angle_limit = source_bends ? 0.0 : options.spine_angle_limit;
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

std::vector<SpineBendStats> spineBendStats(const std::vector<BodyPose>& poses,
                                           const std::vector<double>& source_bends,
                                           double limit_degrees) {
  const std::pair<int, const char*> joints[] = {
      {3, "spine1"}, {6, "spine2"}, {9, "spine3"}, {12, "neck"}};
  std::vector<SpineBendStats> out;
  for (const auto& [j, name] : joints) {
    std::vector<double> a;
    int over = 0;
    for (std::size_t f = 0; f < poses.size(); ++f) {
      const BodyPose& p = poses[f];
      if (static_cast<int>(p.axis_angles.size()) < 3 * (j + 1)) continue;
      a.push_back(
          Eigen::Vector3d(p.axis_angles[3 * j], p.axis_angles[3 * j + 1], p.axis_angles[3 * j + 2])
              .norm() *
          180 / 3.14159265358979323846);
      const bool source_bent = f < source_bends.size() && source_bends[f] >= limit_degrees;
      over += a.back() > limit_degrees && !source_bent;
    }
    SpineBendStats s;
    s.joint = name;
    if (!a.empty()) {
      std::sort(a.begin(), a.end());
      s.p50 = a[a.size() / 2];
      s.p95 = a[(a.size() - 1) * 95 / 100];
      s.max = a.back();
      s.share_over = static_cast<double>(over) / a.size();
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace mojo::engine
