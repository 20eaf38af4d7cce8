#include "engine/fit/joint_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "engine/body/body_model_eval.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/fit/pose_prior.h"
#include "engine/fit/skinned_point_solver.h"
#include "engine/io/text_parser.h"

namespace mojo::engine {
namespace {

// Skeleton joint names per SMPL body joint (index 0..21), one table per family; "" = none,
// "a|b": either name (SNU's numbered woody2 takes spell CMU's Hips as hip). SNU's Toes joints are
// left unmatched: matched to the body's toe-base joints they pull every SNU fit to a 6 mm mean
// residual and a 1.55 m body (2.5 mm and 1.70 m without them; data/mocap_mh_mirror_v2.npz).
struct Family {
  const char* name;
  const char* joints[kBodyJoints];
};

const Family kFamilies[] = {
    {"CMU MotionBuilder / HDM05 BVH",
     {"Hips|hip",
      "LeftUpLeg",
      "RightUpLeg",
      "Spine",
      "LeftLeg",
      "RightLeg",
      "",
      "LeftFoot",
      "RightFoot",
      "Spine1",
      "LeftToeBase",
      "RightToeBase",
      "Neck1",
      "LeftShoulder",
      "RightShoulder",
      "Head",
      "LeftArm",
      "RightArm",
      "LeftForeArm",
      "RightForeArm",
      "LeftHand",
      "RightHand"}},
    {"Acclaim ASF (CMU, HDM05)",
     {"root",      "lfemur",    "rfemur",    "upperback", "ltibia",   "rtibia",
      "",          "lfoot",     "rfoot",     "thorax",    "ltoes",    "rtoes",
      "upperneck", "lclavicle", "rclavicle", "head",      "lhumerus", "rhumerus",
      "lradius",   "rradius",   "lwrist",    "rwrist"}},
    {"SMPL joints (AMASS)",
     {"pelvis",     "left_hip",    "right_hip",    "spine1",     "left_knee",     "right_knee",
      "spine2",     "left_ankle",  "right_ankle",  "spine3",     "left_foot",     "right_foot",
      "neck",       "left_collar", "right_collar", "head",       "left_shoulder", "right_shoulder",
      "left_elbow", "right_elbow", "left_wrist",   "right_wrist"}},
    {"CMU Daz", {"hip",    "lThigh", "rThigh",   "abdomen",  "lShin", "rShin",   "",        "lFoot",
                 "rFoot",  "chest",  "",         "",         "neck",  "lCollar", "rCollar", "head",
                 "lShldr", "rShldr", "lForeArm", "rForeArm", "lHand", "rHand"}},
};

// Name fragments for the fallback (lower case; side from l/left/_l, r/right/_r).
const char* kFallback[kBodyJoints][3] = {{"hips", "pelvis", "hip"},
                                         {"upperleg", "upleg", "thigh"},
                                         {"upperleg", "upleg", "thigh"},
                                         {"spine", "lowerback", "abdomen"},
                                         {"lowerleg", "leg", "shin"},
                                         {"lowerleg", "leg", "shin"},
                                         {"spine1", "spine2", "chest"},
                                         {"foot", "ankle", ""},
                                         {"foot", "ankle", ""},
                                         {"spine2", "chest", "upperchest"},
                                         {"toe", "toebase", ""},
                                         {"toe", "toebase", ""},
                                         {"neck", "", ""},
                                         {"shoulder", "collar", "clavicle"},
                                         {"shoulder", "collar", "clavicle"},
                                         {"head", "", ""},
                                         {"upperarm", "arm", "shldr"},
                                         {"upperarm", "arm", "shldr"},
                                         {"forearm", "lowerarm", "elbow"},
                                         {"forearm", "lowerarm", "elbow"},
                                         {"hand", "wrist", ""},
                                         {"hand", "wrist", ""}};

int sideOf(int smpl_joint) {
  static const int kSide[kBodyJoints] = {0,  1, -1, 0,  1, -1, 0,  1, -1, 0, 1,
                                         -1, 0, 1,  -1, 0, 1,  -1, 1, -1, 1, -1};
  return kSide[smpl_joint];
}

struct JointResidual {
  const BodyModel* model;
  std::vector<JointCorrespondence> pairs;
  std::vector<Eigen::Vector3d> targets;  // [C] positions
  std::vector<double> weights;
  const std::vector<std::vector<Eigen::Vector3d>>* parts = nullptr;  // [C][G]: p[3] = d [G]

  template <typename T>
  bool operator()(T const* const* p, T* residuals) const {
    const int J = model->numJoints();
    std::vector<T> joints(3 * J);
    evaluateBodyPoints<T>(*model, p[0], p[1], p[2], model->numShapes(), nullptr, 0, nullptr,
                          joints.data());
    for (std::size_t i = 0; i < targets.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        T point = joints[3 * pairs[i].body_joint + k];
        if (!pairs[i].blend.empty()) {
          point = T(0);
          for (const auto& [j, c] : pairs[i].blend) point += T(c) * joints[3 * j + k];
        }
        T target = T(targets[i][k]);
        if (parts) {
          for (std::size_t g = 0; g < (*parts)[i].size(); ++g)
            target += p[3][g] * T((*parts)[i][g][k]);
        }
        residuals[3 * i + k] = T(weights[i]) * (point - target);
      }
    }
    return true;
  }
};

class ScaledIdentity : public ceres::CostFunction {
 public:
  ScaledIdentity(int size, double weight, int skip) : scale_(std::sqrt(weight)), skip_(skip) {
    set_num_residuals(size - skip);
    mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    const int n = num_residuals(), size = n + skip_;
    for (int i = 0; i < n; ++i) r[i] = scale_ * x[0][skip_ + i];
    if (jac && jac[0]) {
      std::fill(jac[0], jac[0] + n * size, 0.0);
      for (int i = 0; i < n; ++i) jac[0][i * size + skip_ + i] = scale_;
    }
    return true;
  }

 private:
  double scale_;
  int skip_;
};

int matchedJoint(const std::vector<JointCorrespondence>& pairs, int body_joint) {
  for (const auto& p : pairs) {
    if (p.body_joint == body_joint && !p.spine_point) return p.skeleton_joint;
  }
  return -1;
}

// Spine, neck and pelvis (see bodyCorrespondence). Lengths are measured from the midpoint of
// the hips on both sides, so a skeleton's pelvis joint 6 cm above its hips (CMU) and the body's
// 1 cm above its own (MakeHuman) start the chains at the same level.
void torsoCorrespondences(const Skeleton& skeleton, const BodyModel& model,
                          std::vector<JointCorrespondence>* pairs) {
  const int pelvis = matchedJoint(*pairs, 0), head = matchedJoint(*pairs, 15);
  const int lhip = matchedJoint(*pairs, 1), rhip = matchedJoint(*pairs, 2);
  if (pelvis < 0 || head < 0 || lhip < 0 || rhip < 0) return;
  std::vector<int> chain;  // skeleton joints between the pelvis and the head, bottom up
  for (int s = skeleton.joint(head).parent; s != pelvis; s = skeleton.joint(s).parent) {
    if (s < 0) return;  // the head does not hang from the pelvis joint
    chain.push_back(s);
  }
  std::reverse(chain.begin(), chain.end());
  const std::vector<Eigen::Vector3d> P = skeleton.restPositions();
  const Eigen::Vector3d mid_s = 0.5 * (P[lhip] + P[rhip]);
  const auto rest = model.restJoints({});
  const Eigen::Vector3d mid_b = 0.5 * (rest[1] + rest[2]);
  std::vector<double> along;  // skeleton arc length from the hips' midpoint to chain[k]
  double length = (P[pelvis] - mid_s).norm();
  for (int s : chain) along.push_back(length += skeleton.joint(s).offset.norm());
  length += skeleton.joint(head).offset.norm();
  const int body_chain[] = {0, 3, 6, 9, 12, 15};
  double body_along[6] = {(rest[0] - mid_b).norm()};
  for (int i = 1; i < 6; ++i)
    body_along[i] = body_along[i - 1] + (rest[body_chain[i]] - rest[body_chain[i - 1]]).norm();
  if (!(length > 0) || !(body_along[5] > 0)) return;
  pairs->erase(std::remove_if(pairs->begin(), pairs->end(),
                              [](const JointCorrespondence& p) {
                                return p.body_joint == 3 || p.body_joint == 6 ||
                                       p.body_joint == 9 || p.body_joint == 12;
                              }),
               pairs->end());
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const double at = along[k] / length * body_along[5];
    // Below the neck, skeletons and bodies curve their spines differently at rest (MakeHuman's
    // pelvis-to-spine1 bone leans back 26 degrees, mocap spines are straight): matching points
    // there bends the body's spine into the skeleton's curve. The torso is set by the pelvis,
    // the neck, the head and the shoulders; the pose prior spreads the bend over the spine.
    if (at < body_along[4] - 1e-9) continue;
    int i = 0;
    while (i < 4 && body_along[i + 1] < at) ++i;
    const double seg = body_along[i + 1] - body_along[i];
    const double f = std::clamp(seg > 0 ? (at - body_along[i]) / seg : 0.0, 0.0, 1.0);
    JointCorrespondence c;
    c.skeleton_joint = chain[k];
    c.body_joint = f < 0.5 ? body_chain[i] : body_chain[i + 1];
    c.blend = {{body_chain[i], 1 - f}, {body_chain[i + 1], f}};
    c.carrier = body_chain[i];
    c.spine_point = true;
    pairs->push_back(c);
  }
  // The pelvis: the point at the skeleton's pelvis height above the hips (as a fraction of the
  // torso) on the body's line from the hips' midpoint to spine1; it moves with the pelvis.
  const Eigen::Vector3d up_s = (P[head] - mid_s).normalized(),
                        up_b = (rest[15] - mid_b).normalized();
  const double h_s = (P[pelvis] - mid_s).dot(up_s) / length * body_along[5];
  const double h3 = (rest[3] - mid_b).dot(up_b);
  if (!(h3 > 1e-3)) return;
  const double alpha = std::clamp(h_s / h3, -0.5, 1.5);
  for (auto& c : *pairs) {
    if (c.body_joint != 0 || c.spine_point) continue;
    c.blend = {{1, 0.5 * (1 - alpha)}, {2, 0.5 * (1 - alpha)}, {3, alpha}};
    c.carrier = 0;
  }
}

// The spine and neck terms of JointFitOptions on a full pose vector [3 J]: residuals
// sqrt(w) theta_k and sqrt(limit_weight) * (|theta_k| - limit) beyond the limit.
class SpinePrior : public ceres::CostFunction {
 public:
  SpinePrior(int size, const JointFitOptions& o)
      : size_(size),
        w_(std::sqrt(o.spine_prior_weight)),
        limit_(o.spine_limit),
        lw_(std::sqrt(o.spine_limit_weight)) {
    set_num_residuals(2 * 12);
    mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    if (jac && jac[0]) std::fill(jac[0], jac[0] + 24 * size_, 0.0);
    int i = 0;
    for (int j : kSpineJoints) {
      for (int k = 0; k < 3; ++k, ++i) {
        const int col = 3 * j + k;
        const double t = x[0][col];
        r[i] = w_ * t;
        const double over = limit_ > 0 ? std::max(0.0, std::abs(t) - limit_) : 0.0;
        r[12 + i] = lw_ * over * (t < 0 ? -1 : 1);
        if (jac && jac[0]) {
          jac[0][i * size_ + col] = w_;
          jac[0][(12 + i) * size_ + col] = over > 0 ? lw_ : 0.0;
        }
      }
    }
    return true;
  }

 private:
  static constexpr int kSpineJoints[4] = {3, 6, 9, 12};
  int size_;
  double w_, limit_, lw_;
};

}  // namespace

Eigen::Vector3d correspondencePoint(const JointCorrespondence& pair,
                                    const std::vector<Eigen::Vector3d>& joints) {
  if (pair.blend.empty()) return joints[pair.body_joint];
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (const auto& [j, c] : pair.blend) p += c * joints[j];
  return p;
}

Expected<std::vector<JointCorrespondence>> bodyCorrespondence(const Skeleton& skeleton,
                                                              const BodyModel& model,
                                                              std::string* family) {
  if (model.numJoints() < kBodyJoints)
    return Error("retargeting needs a body model with the 22 SMPL body joints");
  // Names compare without case: rigs spell the same joints "Hips" / "hip" or "Head" / "HEad"
  // (SNU's), and one skeleton never has two joints that differ only by case.
  auto exact = [&](const std::string& names) {
    std::size_t start = 0;
    while (start <= names.size()) {
      const std::size_t bar = std::min(names.find('|', start), names.size());
      const std::string want = toLower(names.substr(start, bar - start));
      for (int j = 0; j < skeleton.numJoints(); ++j) {
        if (!skeleton.joint(j).end_site && toLower(skeleton.joint(j).name) == want) return j;
      }
      start = bar + 1;
    }
    return -1;
  };
  for (const Family& f : kFamilies) {
    std::vector<JointCorrespondence> out;
    for (int b = 0; b < kBodyJoints; ++b) {
      if (!*f.joints[b]) continue;
      int s = exact(f.joints[b]);
      // Collar joints are defined differently by every skeleton (the CMU/Acclaim clavicle starts
      // at the midline, SMPL's collar sits ~7 cm out): not used.
      if (s >= 0 && b != 13 && b != 14) out.push_back(JointCorrespondence::joint(s, b));
    }
    if (out.size() >= 16) {
      if (family) *family = f.name;
      torsoCorrespondences(skeleton, model, &out);
      return out;
    }
  }
  // Fallback: names containing a fragment, with the side from the name.
  std::vector<JointCorrespondence> out;
  std::vector<bool> taken(skeleton.numJoints(), false);
  for (int b = 0; b < kBodyJoints; ++b) {
    int best = -1;
    for (const char* frag : kFallback[b]) {
      if (!*frag || best >= 0) continue;
      for (int j = 0; j < skeleton.numJoints() && best < 0; ++j) {
        if (taken[j] || skeleton.joint(j).end_site) continue;
        std::string n = toLower(skeleton.joint(j).name);
        int side = 0;
        if (startsWith(n, "left") || startsWith(n, "l_") || n.find("_l") == n.size() - 2 ||
            (n.size() > 1 && n[0] == 'l' &&
             std::isupper(static_cast<unsigned char>(skeleton.joint(j).name[1]))))
          side = 1;
        if (startsWith(n, "right") || startsWith(n, "r_") || n.find("_r") == n.size() - 2 ||
            (n.size() > 1 && n[0] == 'r' &&
             std::isupper(static_cast<unsigned char>(skeleton.joint(j).name[1]))))
          side = -1;
        if (side != sideOf(b)) continue;
        std::string stripped = n;
        for (const char* s : {"left", "right", "l_", "r_", "_l", "_r"}) {
          auto pos = stripped.find(s);
          if (pos != std::string::npos) stripped.erase(pos, std::string(s).size());
        }
        if (stripped == frag ||
            (stripped.find(frag) != std::string::npos && std::string(frag).size() >= 4))
          best = j;
      }
    }
    if (best >= 0) {
      taken[best] = true;
      if (b != 13 && b != 14) out.push_back(JointCorrespondence::joint(best, b));
    }
  }
  if (out.size() < 12) {
    return Error("cannot map the skeleton to the body: only " + std::to_string(out.size()) +
                 " of the 22 body joints matched by name (expected CMU, HDM05, Daz names or "
                 "Hips/UpperLeg_L style)");
  }
  if (family) *family = "name matching";
  torsoCorrespondences(skeleton, model, &out);
  return out;
}

Status JointFitOptions::validate() const {
  if (!(pose_prior_weight >= 0) || !(shape_prior_weight >= 0) || !(spine_prior_weight >= 0) ||
      !(spine_limit_weight >= 0))
    return Error("joint fit: prior weights must be >= 0");
  if (!(spine_limit >= 0 && spine_limit <= 3.2))
    return Error("joint fit: spine_limit must be 0 to pi radians");
  if (!(spine_angle_limit >= 0 && spine_angle_limit <= 3.2) || !(spine_angle_limit_weight >= 0))
    return Error("joint fit: spine_angle_limit must be 0 to pi radians and its weight >= 0");
  if (max_iterations < 1 || max_iterations > 100000)
    return Error("joint fit: max_iterations must be 1 to 100000");
  return Status::Ok();
}

namespace {

Status checkWindowInputs(const std::vector<JointCorrespondence>& pairs,
                         const std::vector<std::vector<Eigen::Vector3d>>& targets,
                         const std::vector<BodyPose>& init) {
  if (targets.empty()) return Error("joint fit: no frames");
  if (!init.empty() && init.size() != targets.size())
    return Error("joint fit: one initial pose per frame expected");
  for (const auto& frame : targets) {
    if (frame.size() != pairs.size())
      return Error("joint fit: every frame needs one position per correspondence");
    for (const auto& p : frame) {
      if (!p.allFinite()) return Error("joint fit: a target joint position is not finite");
    }
  }
  return Status::Ok();
}

// The window's parameter blocks as Ceres sees them.
struct WindowParameters {
  std::vector<std::vector<double>> trans, pose;  // per frame [3], [3 J]
  std::vector<double> betas;                     // [max(S, 1)]
  std::vector<double> deltas;                    // [max(G, 1)] bone-group scale deltas
  int G = 0;                                     // bone groups of the scaled targets
};

// Per frame the initial pose, or the rest pose placed so the pelvis correspondence (or the
// first) lands on its target.
Status initialPoses(const BodyModel& model, const std::vector<JointCorrespondence>& pairs,
                    const std::vector<std::vector<Eigen::Vector3d>>& targets,
                    const std::vector<BodyPose>& init, WindowParameters* w) {
  const int J = model.numJoints(), F = static_cast<int>(targets.size());
  w->trans.assign(F, std::vector<double>(3));
  w->pose.assign(F, std::vector<double>(3 * J, 0.0));
  for (int f = 0; f < F; ++f) {
    if (!init.empty()) {
      MOJO_RETURN_IF_ERROR(model.checkPose(init[f]));
      for (int k = 0; k < 3; ++k) w->trans[f][k] = init[f].translation[k];
      w->pose[f] = init[f].axis_angles;
    } else {
      auto rest = model.restJoints({});
      int c0 = 0;
      for (std::size_t c = 0; c < pairs.size(); ++c) {
        if (pairs[c].body_joint == 0) c0 = static_cast<int>(c);
      }
      Eigen::Vector3d t = targets[f][c0] - correspondencePoint(pairs[c0], rest);
      for (int k = 0; k < 3; ++k) w->trans[f][k] = t[k];
    }
  }
  return Status::Ok();
}

// The scaled targets' bone-group count G (0 without) and the deltas' start, checked.
Status scaleDeltas(const ScaledTargets* scaled, int F, std::size_t pairs, WindowParameters* w) {
  int G = 0;
  if (scaled) {
    if (static_cast<int>(scaled->parts.size()) != F)
      return Error("joint fit: scaled target parts must cover every frame");
    G = scaled->parts.empty() || scaled->parts[0].empty()
            ? 0
            : static_cast<int>(scaled->parts[0][0].size());
    for (const auto& frame : scaled->parts) {
      if (frame.size() != pairs)
        return Error("joint fit: one part list per correspondence expected");
      for (const auto& c : frame) {
        if (static_cast<int>(c.size()) != G)
          return Error("joint fit: every part list needs G entries");
      }
    }
  }
  w->G = G;
  w->deltas.assign(std::max(G, 1), 0.0);
  if (scaled && !scaled->start.empty()) {
    if (static_cast<int>(scaled->start.size()) != G)
      return Error("joint fit: start needs G values");
    std::copy(scaled->start.begin(), scaled->start.end(), w->deltas.begin());
  }
  return Status::Ok();
}

// Per frame the joint residuals and the pose and spine priors; the shape prior, the scale
// deltas' prior and bounds.
void addWindowResiduals(const BodyModel& model, const std::vector<JointCorrespondence>& pairs,
                        const std::vector<std::vector<Eigen::Vector3d>>& targets,
                        const JointFitOptions& options, const ScaledTargets* scaled,
                        WindowParameters* w, ceres::Problem* problem) {
  const int J = model.numJoints(), S = model.numShapes(), F = static_cast<int>(targets.size());
  const int G = w->G;
  for (int f = 0; f < F; ++f) {
    auto* functor = new JointResidual{&model, pairs, targets[f], {}};
    for (std::size_t c = 0; c < pairs.size(); ++c) functor->weights.push_back(pairs[c].weight);
    if (G > 0) functor->parts = &scaled->parts[f];
    auto* cost = new ceres::DynamicAutoDiffCostFunction<JointResidual, 8>(functor);
    cost->AddParameterBlock(3);
    cost->AddParameterBlock(3 * J);
    cost->AddParameterBlock(std::max(S, 1));
    if (G > 0) cost->AddParameterBlock(G);
    cost->SetNumResiduals(3 * static_cast<int>(pairs.size()));
    std::vector<double*> blocks = {w->trans[f].data(), w->pose[f].data(), w->betas.data()};
    if (G > 0) blocks.push_back(w->deltas.data());
    problem->AddResidualBlock(cost, nullptr, blocks);
    if (options.pose_prior_weight > 0) {
      problem->AddResidualBlock(new ScaledIdentity(3 * J, options.pose_prior_weight, 3), nullptr,
                                w->pose[f].data());
    }
    if (options.spine_prior_weight > 0 || options.spine_limit > 0) {
      problem->AddResidualBlock(new SpinePrior(3 * J, options), nullptr, w->pose[f].data());
    }
  }
  if (S > 0 && options.shape_prior_weight > 0 && options.fit_shape) {
    problem->AddResidualBlock(new ScaledIdentity(S, options.shape_prior_weight * F, 0), nullptr,
                              w->betas.data());
  }
  if (S == 0 || !options.fit_shape) problem->SetParameterBlockConstant(w->betas.data());
  if (G > 0) {
    if (scaled->prior_weight > 0)
      problem->AddResidualBlock(new ScaledIdentity(G, scaled->prior_weight * F, 0), nullptr,
                                w->deltas.data());
    for (int g = 0; g < G; ++g) {
      problem->SetParameterLowerBound(w->deltas.data(), g, scaled->min_delta);
      problem->SetParameterUpperBound(w->deltas.data(), g, scaled->max_delta);
    }
  }
}

Status solveWindow(int F, const JointFitOptions& options, ceres::Problem* problem) {
  ceres::Solver::Options so;
  so.linear_solver_type = F > 4 ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(so.sparse_linear_algebra_library_type)) {
    so.linear_solver_type = ceres::DENSE_QR;
  }
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 2;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  if (summary.termination_type == ceres::FAILURE) return Error("joint fit: " + summary.message);
  return Status::Ok();
}

// The fitted poses and every correspondence's error (metres) against its (scaled) target.
Status windowResult(const BodyModel& model, const std::vector<JointCorrespondence>& pairs,
                    const std::vector<std::vector<Eigen::Vector3d>>& targets,
                    const ScaledTargets* scaled, const WindowParameters& w,
                    JointFitResult* result) {
  const int S = model.numShapes(), F = static_cast<int>(targets.size()), G = w.G;
  result->betas.assign(w.betas.begin(), w.betas.begin() + S);
  result->scale_deltas.assign(w.deltas.begin(), w.deltas.begin() + G);
  for (int f = 0; f < F; ++f) {
    BodyPose& p = result->poses[f];
    p.translation = Eigen::Vector3d(w.trans[f][0], w.trans[f][1], w.trans[f][2]);
    p.axis_angles = w.pose[f];
    p.betas = result->betas;
    MOJO_ASSIGN_OR_RETURN(auto out, model.evaluateSubset(p, {}));
    for (std::size_t c = 0; c < pairs.size(); ++c) {
      Eigen::Vector3d target = targets[f][c];
      for (int g = 0; g < G; ++g) target += w.deltas[g] * scaled->parts[f][c][g];
      result->joint_errors.push_back((correspondencePoint(pairs[c], out.joints) - target).norm());
    }
  }
  std::vector<double> sorted = result->joint_errors;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double e : sorted) sum += e;
  result->mean_error = sum / sorted.size();
  result->p95_error = sorted[static_cast<std::size_t>(0.95 * (sorted.size() - 1))];
  return Status::Ok();
}

}  // namespace

Expected<JointFitResult> fitJointsWindow(const BodyModel& model,
                                         const std::vector<JointCorrespondence>& pairs,
                                         const std::vector<std::vector<Eigen::Vector3d>>& targets,
                                         const std::vector<BodyPose>& init,
                                         const JointFitOptions& options,
                                         const ScaledTargets* scaled) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(checkWindowInputs(pairs, targets, init));
  const int S = model.numShapes(), F = static_cast<int>(targets.size());
  JointFitResult result;
  result.betas.assign(S, 0.0);
  result.poses.resize(F);
  WindowParameters w;
  MOJO_RETURN_IF_ERROR(initialPoses(model, pairs, targets, init, &w));
  ceres::Problem problem;
  w.betas.assign(std::max(S, 1), 0.0);
  for (std::size_t k = 0; k < options.betas.size() && static_cast<int>(k) < S; ++k)
    w.betas[k] = options.betas[k];
  MOJO_RETURN_IF_ERROR(scaleDeltas(scaled, F, pairs.size(), &w));
  addWindowResiduals(model, pairs, targets, options, scaled, &w, &problem);
  MOJO_RETURN_IF_ERROR(solveWindow(F, options, &problem));
  MOJO_RETURN_IF_ERROR(windowResult(model, pairs, targets, scaled, w, &result));
  return result;
}

namespace {

// The per-frame fit's joint priors: the isotropic pose prior on joints 1..21, stronger on the
// spine and neck (spine1, spine2, spine3, neck), with their box and cone limits.
std::vector<JointPriorTerm> framePriorTerms(int J, const JointFitOptions& options) {
  std::vector<double> weight(J, 0.0);
  for (int j = 1; j <= 21 && j < J; ++j) weight[j] = options.pose_prior_weight;
  for (int j : {3, 6, 9, 12}) weight[j] = options.pose_prior_weight + options.spine_prior_weight;
  std::vector<JointPriorTerm> priors = isotropicPriorTerms(J, weight);
  for (int j : {3, 6, 9, 12}) {
    if (options.spine_limit > 0) {
      priors[j].lower = Eigen::Vector3d::Constant(-options.spine_limit);
      priors[j].upper = Eigen::Vector3d::Constant(options.spine_limit);
      priors[j].limit_weight = options.spine_limit_weight;
    }
    if (options.spine_angle_limit > 0) {
      priors[j].angle_limit = options.spine_angle_limit;
      priors[j].angle_limit_weight = options.spine_angle_limit_weight;
    }
  }
  return priors;
}

}  // namespace

Expected<JointFitResult> fitJointsFrame(const BodyModel& model,
                                        const std::vector<JointCorrespondence>& pairs,
                                        const std::vector<Eigen::Vector3d>& targets,
                                        const BodyPose& init, const JointFitOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(model.checkPose(init));
  if (targets.size() != pairs.size())
    return Error("joint fit: one target per correspondence expected");
  for (const auto& p : targets) {
    if (!p.allFinite()) return Error("joint fit: a target joint position is not finite");
  }
  if (model.hasPoseCorrectives()) {
    JointFitOptions o = options;
    o.fit_shape = false;
    o.betas = init.betas;
    return fitJointsWindow(model, pairs, {targets}, {init}, o);
  }
  const int J = model.numJoints();
  const auto& parents = model.arrays().parents;
  SkinnedPointProblem problem;
  problem.model = &model;
  problem.rest_joints = model.restJoints(init.betas);
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const int b = pairs[c].body_joint;
    bool valid = b >= 0 && b < J && (pairs[c].blend.empty() || pairs[c].carrier >= 0);
    for (const auto& [j, w] : pairs[c].blend)
      valid = valid && j >= 0 && j < J && pairs[c].carrier < J;
    if (!valid) return Error("joint fit: a correspondence names no body joint");
    SkinnedPoint p;
    p.rest = correspondencePoint(pairs[c], problem.rest_joints);
    // A joint moves with its parent; a blended point with its carrier.
    p.weights = {{!pairs[c].blend.empty() ? pairs[c].carrier
                  : parents[b] >= 0       ? parents[b]
                                          : b,
                  1.0}};
    p.target = targets[c];
    p.scale = pairs[c].weight;
    problem.points.push_back(std::move(p));
  }
  // Stage 1: translation and global orientation; stage 2: the body joints. Hands stay as given.
  problem.stage_of.assign(J, 3);
  problem.stage_of[0] = 0;
  for (int j = 1; j <= 21 && j < J; ++j) problem.stage_of[j] = 1;
  problem.priors = framePriorTerms(J, options);
  problem.stage_iterations[0] = 10;
  problem.stage_iterations[1] = options.max_iterations;
  problem.stage_iterations[2] = 0;
  problem.function_tolerance = 1e-9;
  MOJO_ASSIGN_OR_RETURN(auto solved,
                        solveSkinnedPoints(problem, init.translation, init.axis_angles));
  JointFitResult result;
  result.betas = init.betas;
  result.betas.resize(model.numShapes(), 0.0);
  BodyPose pose = init;
  pose.translation = solved.translation;
  pose.axis_angles = solved.axis_angles;
  pose.betas = result.betas;
  MOJO_ASSIGN_OR_RETURN(auto out, model.evaluateSubset(pose, {}));
  for (std::size_t c = 0; c < pairs.size(); ++c)
    result.joint_errors.push_back((correspondencePoint(pairs[c], out.joints) - targets[c]).norm());
  double sum = 0;
  for (double e : result.joint_errors) sum += e;
  std::vector<double> sorted = result.joint_errors;
  std::sort(sorted.begin(), sorted.end());
  result.mean_error = sum / sorted.size();
  result.p95_error = sorted[static_cast<std::size_t>(0.95 * (sorted.size() - 1))];
  result.poses.push_back(std::move(pose));
  return result;
}

}  // namespace mojo::engine
