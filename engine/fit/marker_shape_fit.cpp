#include "engine/fit/marker_shape_fit.h"

#include <Eigen/Dense>
#include <cmath>

#include "engine/body/smpl_skeleton.h"
#include "engine/fit/rigid_alignment.h"

namespace mojo::engine {

Status MarkerShapeFitOptions::validate() const {
  if (rounds < 1 || rounds > 100) return Error("shape fit: rounds must be 1 to 100");
  if (!(shape_prior_weight >= 0)) return Error("shape fit: shape_prior_weight must be >= 0");
  return pose.validate();
}

BodyPose alignedRestPoseToMarkers(const BodyModel& model, const MarkerLayout& layout,
                                  const std::vector<Eigen::Vector3d>& targets,
                                  const std::vector<double>& betas) {
  BodyPose pose = model.restPose();
  for (std::size_t s = 0; s < betas.size() && s < pose.betas.size(); ++s) pose.betas[s] = betas[s];
  auto rest = model.evaluateSubset(pose, layout.vertex_ids);
  if (!rest.ok()) return pose;
  alignRigidly(rest->vertices, targets, rest->joints[0], &pose);
  return pose;
}

namespace {

constexpr int kFrameParams = 3 + 3 * kBodyJoints;  // per-frame parameters (hands stay as fitted)

// A parameter q of the per-frame block: translation (q < 3), then axis-angles.
void setParam(BodyPose* p, int q, double delta) {
  if (q < 3)
    p->translation[q] += delta;
  else
    p->axis_angles[q - 3] += delta;
}

// The joint problem over the shape and every frame's pose: marker residuals (metres), the pose
// prior on the body joints (wp) and the shape prior (ws, scaled by the frame count).
class ShapeAndPoses {
 public:
  ShapeAndPoses(const BodyModel& model, const MarkerLayout& layout,
                const std::vector<std::vector<Eigen::Vector3d>>& frames,
                const MarkerShapeFitOptions& options)
      : model_(model),
        layout_(layout),
        frames_(frames),
        M_(layout.size()),
        F_(static_cast<int>(frames.size())),
        wp_(options.pose.pose_prior_weight),
        ws_(options.shape_prior_weight * F_) {}

  // Frame f's marker residuals [3 M] under p.
  Status residuals(const BodyPose& p, int f, Eigen::VectorXd* out) const {
    MOJO_ASSIGN_OR_RETURN(auto e, model_.evaluateSubset(p, layout_.vertex_ids));
    out->resize(3 * M_);
    for (int m = 0; m < M_; ++m) out->segment<3>(3 * m) = e.vertices[m] - frames_[f][m];
    return Status::Ok();
  }

  Status totalCost(const std::vector<BodyPose>& poses, const std::vector<double>& betas,
                   double* cost) const {
    double c = 0;
    Eigen::VectorXd res;
    for (int f = 0; f < F_; ++f) {
      BodyPose p = poses[f];
      p.betas = betas;
      MOJO_RETURN_IF_ERROR(residuals(p, f, &res));
      c += res.squaredNorm();
      for (int k = 6; k < kFrameParams; ++k) c += wp_ * p.axis_angles[k - 3] * p.axis_angles[k - 3];
    }
    for (double b : betas) c += ws_ * b * b;
    *cost = c;
    return Status::Ok();
  }

  // The Gauss-Newton normal equations, per-frame blocks apart: Jacobians by forward differences
  // of the marker evaluation (exact in beta: the markers are affine in it).
  struct Normal {
    Eigen::MatrixXd hbb;                    // [S, S]
    Eigen::VectorXd gb;                     // [S]
    std::vector<Eigen::MatrixXd> htt, htb;  // per frame [Q, Q], [Q, S]
    std::vector<Eigen::VectorXd> gt;        // per frame [Q]
  };

  Expected<Normal> linearise(const MarkerShapeFitResult& r) const {
    const int S = static_cast<int>(r.betas.size()), Q = kFrameParams;
    Normal n;
    n.hbb = Eigen::MatrixXd::Identity(S, S) * ws_;
    n.gb = ws_ * Eigen::Map<const Eigen::VectorXd>(r.betas.data(), S);
    n.htt.resize(F_), n.htb.resize(F_), n.gt.resize(F_);
    for (int f = 0; f < F_; ++f) {
      BodyPose p = r.poses[f];
      p.betas = r.betas;
      Eigen::VectorXd r0, r1;
      MOJO_RETURN_IF_ERROR(residuals(p, f, &r0));
      Eigen::MatrixXd jt(3 * M_, Q), jb(3 * M_, S);
      const double h = 1e-6;
      for (int q = 0; q < Q; ++q) {
        BodyPose d = p;
        setParam(&d, q, h);
        MOJO_RETURN_IF_ERROR(residuals(d, f, &r1));
        jt.col(q) = (r1 - r0) / h;
      }
      for (int s2 = 0; s2 < S; ++s2) {
        BodyPose d = p;
        d.betas[s2] += 1.0;
        MOJO_RETURN_IF_ERROR(residuals(d, f, &r1));
        jb.col(s2) = r1 - r0;
      }
      n.htt[f] = jt.transpose() * jt;
      n.gt[f] = jt.transpose() * r0;
      for (int k = 6; k < Q; ++k) n.htt[f](k, k) += wp_, n.gt[f][k] += wp_ * p.axis_angles[k - 3];
      n.htb[f] = jt.transpose() * jb;
      n.hbb += jb.transpose() * jb;
      n.gb += jb.transpose() * r0;
    }
    return n;
  }

  // The damped step with the per-frame blocks eliminated (Schur complement), applied to r's
  // poses and betas.
  void dampedStep(const Normal& n, double lambda, const MarkerShapeFitResult& r,
                  std::vector<BodyPose>* poses, std::vector<double>* betas) const {
    const int S = static_cast<int>(r.betas.size());
    Eigen::MatrixXd red = n.hbb;
    Eigen::VectorXd rhs = n.gb;
    std::vector<Eigen::LDLT<Eigen::MatrixXd>> inv(F_);
    for (int f = 0; f < F_; ++f) {
      Eigen::MatrixXd damped = n.htt[f];
      damped.diagonal().array() += lambda * (1.0 + n.htt[f].diagonal().array());
      inv[f].compute(damped);
      red -= n.htb[f].transpose() * inv[f].solve(n.htb[f]);
      rhs -= n.htb[f].transpose() * inv[f].solve(n.gt[f]);
    }
    red.diagonal().array() += lambda * (1.0 + n.hbb.diagonal().array());
    const Eigen::VectorXd db = -red.ldlt().solve(rhs);
    *poses = r.poses;
    *betas = r.betas;
    for (int s2 = 0; s2 < S; ++s2) (*betas)[s2] += db[s2];
    for (int f = 0; f < F_; ++f) {
      const Eigen::VectorXd dt = -inv[f].solve(n.gt[f] + n.htb[f] * db);
      for (int q = 0; q < kFrameParams; ++q) setParam(&(*poses)[f], q, dt[q]);
    }
  }

 private:
  const BodyModel& model_;
  const MarkerLayout& layout_;
  const std::vector<std::vector<Eigen::Vector3d>>& frames_;
  const int M_, F_;
  const double wp_, ws_;
};

Status checkFrames(const BodyModel& model, const MarkerLayout& layout,
                   const std::vector<std::vector<Eigen::Vector3d>>& frames) {
  MOJO_RETURN_IF_ERROR(layout.validateFor(model));
  if (frames.empty()) return Error("shape fit: no frames");
  const int M = layout.size();
  for (const auto& f : frames) {
    if (static_cast<int>(f.size()) != M)
      return Error("shape fit: every frame needs the layout's " + std::to_string(M) + " markers");
    for (const auto& p : f) {
      if (!p.allFinite()) return Error("shape fit: a marker position is not finite");
    }
  }
  return Status::Ok();
}

// 2. Shape and poses together: Levenberg-Marquardt over [beta, (translation, global
// orientation, body joints) per frame]; up to 8 damping increases per iteration.
Status refineShapeAndPoses(const ShapeAndPoses& problem, int iterations, MarkerShapeFitResult* r) {
  const int S = static_cast<int>(r->betas.size());
  double cost = 0, lambda = 1e-3;
  MOJO_RETURN_IF_ERROR(problem.totalCost(r->poses, r->betas, &cost));
  for (int it = 0; it < iterations && S > 0; ++it) {
    MOJO_ASSIGN_OR_RETURN(const ShapeAndPoses::Normal n, problem.linearise(*r));
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      std::vector<BodyPose> poses;
      std::vector<double> betas;
      problem.dampedStep(n, lambda, *r, &poses, &betas);
      double trial = 0;
      MOJO_RETURN_IF_ERROR(problem.totalCost(poses, betas, &trial));
      if (std::isfinite(trial) && trial < cost) {
        const double gain = (cost - trial) / std::max(cost, 1e-30);
        r->poses = poses, r->betas = betas, cost = trial;
        lambda = std::max(lambda / 5, 1e-9);
        improved = true;
        if (gain < 1e-9) it = iterations;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return Status::Ok();
}

}  // namespace

Expected<MarkerShapeFitResult> fitMarkerShape(
    const BodyModel& model, const MarkerLayout& layout,
    const std::vector<std::vector<Eigen::Vector3d>>& frames, const MarkerShapeFitOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(checkFrames(model, layout, frames));
  const int M = layout.size(), S = model.numShapes(), F = static_cast<int>(frames.size());
  MarkerShapeFitResult r;
  r.betas.assign(S, 0.0);
  r.poses.resize(F);
  // 1. Poses with the mean shape, each frame warm-started from the previous one.
  for (int f = 0; f < F; ++f) {
    BodyPose init =
        f > 0 ? r.poses[f - 1] : alignedRestPoseToMarkers(model, layout, frames[0], r.betas);
    init.betas = r.betas;
    MOJO_ASSIGN_OR_RETURN(auto fit, fitMarkers(model, layout, frames[f], init, options.pose));
    r.poses[f] = fit.pose;
  }
  const ShapeAndPoses problem(model, layout, frames, options);
  MOJO_RETURN_IF_ERROR(refineShapeAndPoses(problem, 6 * options.rounds, &r));
  for (auto& p : r.poses) p.betas = r.betas;
  // 3. Final poses with the final shape (hands included).
  double sum = 0;
  for (int f = 0; f < F; ++f) {
    MOJO_ASSIGN_OR_RETURN(auto fit, fitMarkers(model, layout, frames[f], r.poses[f], options.pose));
    r.poses[f] = fit.pose;
    for (double e : fit.marker_errors) sum += e * e;
  }
  r.rmse = std::sqrt(sum / (static_cast<double>(F) * M));
  return r;
}

}  // namespace mojo::engine
