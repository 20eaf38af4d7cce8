#include "engine/fit/marker_shape_fit.h"

#include <Eigen/Dense>
#include <cmath>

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

Expected<MarkerShapeFitResult> fitMarkerShape(
    const BodyModel& model, const MarkerLayout& layout,
    const std::vector<std::vector<Eigen::Vector3d>>& frames, const MarkerShapeFitOptions& options) {
  MOJO_RETURN_IF_ERROR(options.validate());
  MOJO_RETURN_IF_ERROR(layout.validateFor(model));
  if (frames.empty()) return Error("shape fit: no frames");
  const int M = layout.size(), S = model.numShapes(), F = static_cast<int>(frames.size());
  for (const auto& f : frames) {
    if (static_cast<int>(f.size()) != M)
      return Error("shape fit: every frame needs the layout's " + std::to_string(M) + " markers");
    for (const auto& p : f) {
      if (!p.allFinite()) return Error("shape fit: a marker position is not finite");
    }
  }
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
  // 2. Shape and poses together: Levenberg-Marquardt over [beta, (translation, global orientation,
  // body joints) per frame], the per-frame blocks eliminated (Schur complement), Jacobians by
  // forward differences of the marker evaluation (exact in beta: the markers are affine in it).
  const int Q = 3 + 3 * 22;  // per-frame parameters (hands stay as fitted)
  auto residuals = [&](const BodyPose& p, int f, Eigen::VectorXd* out) -> Status {
    MOJO_ASSIGN_OR_RETURN(auto e, model.evaluateSubset(p, layout.vertex_ids));
    out->resize(3 * M);
    for (int m = 0; m < M; ++m) out->segment<3>(3 * m) = e.vertices[m] - frames[f][m];
    return Status::Ok();
  };
  auto setParam = [&](BodyPose* p, int q, double delta) {
    if (q < 3)
      p->translation[q] += delta;
    else
      p->axis_angles[q - 3] += delta;
  };
  const double wp = options.pose.pose_prior_weight, ws = options.shape_prior_weight * F;
  auto totalCost = [&](const std::vector<BodyPose>& poses, const std::vector<double>& betas,
                       double* cost) -> Status {
    double c = 0;
    Eigen::VectorXd res;
    for (int f = 0; f < F; ++f) {
      BodyPose p = poses[f];
      p.betas = betas;
      MOJO_RETURN_IF_ERROR(residuals(p, f, &res));
      c += res.squaredNorm();
      for (int k = 6; k < Q; ++k) c += wp * p.axis_angles[k - 3] * p.axis_angles[k - 3];
    }
    for (double b : betas) c += ws * b * b;
    *cost = c;
    return Status::Ok();
  };
  double cost = 0, lambda = 1e-3;
  MOJO_RETURN_IF_ERROR(totalCost(r.poses, r.betas, &cost));
  const int iterations = 6 * options.rounds;
  for (int it = 0; it < iterations && S > 0; ++it) {
    Eigen::MatrixXd hbb = Eigen::MatrixXd::Identity(S, S) * ws;
    Eigen::VectorXd gb = ws * Eigen::Map<const Eigen::VectorXd>(r.betas.data(), S);
    std::vector<Eigen::MatrixXd> htt(F), htb(F);
    std::vector<Eigen::VectorXd> gt(F);
    for (int f = 0; f < F; ++f) {
      BodyPose p = r.poses[f];
      p.betas = r.betas;
      Eigen::VectorXd r0, r1;
      MOJO_RETURN_IF_ERROR(residuals(p, f, &r0));
      Eigen::MatrixXd jt(3 * M, Q), jb(3 * M, S);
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
      htt[f] = jt.transpose() * jt;
      gt[f] = jt.transpose() * r0;
      for (int k = 6; k < Q; ++k) htt[f](k, k) += wp, gt[f][k] += wp * p.axis_angles[k - 3];
      htb[f] = jt.transpose() * jb;
      hbb += jb.transpose() * jb;
      gb += jb.transpose() * r0;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::MatrixXd red = hbb;
      Eigen::VectorXd rhs = gb;
      std::vector<Eigen::LDLT<Eigen::MatrixXd>> inv(F);
      for (int f = 0; f < F; ++f) {
        Eigen::MatrixXd damped = htt[f];
        damped.diagonal().array() += lambda * (1.0 + htt[f].diagonal().array());
        inv[f].compute(damped);
        red -= htb[f].transpose() * inv[f].solve(htb[f]);
        rhs -= htb[f].transpose() * inv[f].solve(gt[f]);
      }
      red.diagonal().array() += lambda * (1.0 + hbb.diagonal().array());
      const Eigen::VectorXd db = -red.ldlt().solve(rhs);
      std::vector<BodyPose> poses = r.poses;
      std::vector<double> betas = r.betas;
      for (int s2 = 0; s2 < S; ++s2) betas[s2] += db[s2];
      for (int f = 0; f < F; ++f) {
        const Eigen::VectorXd dt = -inv[f].solve(gt[f] + htb[f] * db);
        for (int q = 0; q < Q; ++q) setParam(&poses[f], q, dt[q]);
      }
      double trial = 0;
      MOJO_RETURN_IF_ERROR(totalCost(poses, betas, &trial));
      if (std::isfinite(trial) && trial < cost) {
        const double gain = (cost - trial) / std::max(cost, 1e-30);
        r.poses = poses, r.betas = betas, cost = trial;
        lambda = std::max(lambda / 5, 1e-9);
        improved = true;
        if (gain < 1e-9) it = iterations;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  for (auto& p : r.poses) p.betas = r.betas;
  // Final poses with the final shape (hands included).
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
