// Fitting a body model to markers of one frame (MOJO's "projection", docs/method.md section 6)
// with Ceres Levenberg-Marquardt: squared marker residuals plus Gaussian priors on the body and
// hand joint rotations, in three stages: (1) translation and global orientation; (2) + body
// joints; (3) + hand joints. Shape is fixed; every call builds a fresh problem (no solver state
// leaks between frames or samples); warm starts come through `init`.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/pose_prior.h"
#include "engine/io/error.h"

namespace mojo::engine {

class PenetrationProbe;

// The learned prior's weight (squared Mahalanobis distance against m^2) that mojo predict, mojo
// eval and the Studio give their projection fits (MarkerFitOptions' own default, 1e-6, is the
// engine's weak prior for single fits without a chosen weight).
inline constexpr double kLearnedPriorWeight = 1e-3;

struct MarkerFitOptions {
  double pose_prior_weight = 1e-5;  // lambda_1 on |theta_body|^2 (rad^2; markers in m^2)
  double hand_prior_weight = 1e-5;  // lambda_2 on |theta_hand|^2
  // A learned prior (pose_prior.h) replaces the isotropic body term when given: weight times the
  // squared Mahalanobis distance per body joint, plus joint_limit_weight (m^2 per rad^2) times the
  // squared excess over the learned joint-angle limits. Not owned; must outlive the call.
  const PosePrior* pose_prior = nullptr;
  double learned_prior_weight = 1e-6;
  double joint_limit_weight = 0.1;
  int stage_iterations[3] = {20, 40, 20};  // LM iterations per stage; 0 skips a stage
  double function_tolerance = 1e-8;
  // Analytic Jacobians (skinned_point_solver.h; pose correctives included); false: Ceres with
  // automatic differentiation (the reference the analytic path is tested against).
  bool analytic_jacobian = true;
  // Contacts (analytic path only; not part of the paper's projection): after the three stages,
  // the probe's hand and forearm vertices behind the torso surface and its vertices below the
  // floor (model y = floor_height) become extra points pulled contact_margin outside, weighted
  // like markers, and the root and body joints are refitted (contact_iterations LM iterations),
  // up to contact_rounds times while something still penetrates; at most contact_points of each
  // kind per round, deepest first. The probe is built for this body model
  // (engine/metrics/body_penetration.h); not owned, must outlive the call. Null: no contacts.
  const PenetrationProbe* contacts = nullptr;
  double floor_height = 0;        // metres, model y of the floor (0 in a prediction's frame)
  double contact_weight = 10.0;   // per contact point, against marker residuals (m^2)
  double contact_margin = 0.005;  // metres outside the surface
  int contact_rounds = 2;
  int contact_iterations = 5;
  int contact_points = 16;
  Status validate() const;
};

struct MarkerFitResult {
  BodyPose pose;                      // fitted translation and rotations (betas as given)
  std::vector<double> marker_errors;  // [M] metres, |fitted - target| per marker
  double rmse = 0;                    // metres, over markers
  int iterations = 0;                 // LM iterations, all stages
  bool converged = false;
  int contacts = 0;  // contact points added (MarkerFitOptions::contacts)
};

// Joints that the hand stage fits: SMPL-H/SMPL-X finger joints, the built-in body's thumb and
// finger joints; empty for models without hands. The body stage fits joints 1..21.
std::vector<int> handJoints(const BodyModel& model);

// `targets` [M] are the marker positions in the model frame (metres); `init` carries the betas
// and the warm start. Targets must be finite and match the layout.
Expected<MarkerFitResult> fitMarkers(const BodyModel& model, const MarkerLayout& layout,
                                     const std::vector<Eigen::Vector3d>& targets,
                                     const BodyPose& init, const MarkerFitOptions& options = {});

class ThreadPool;

// Many independent fits (samples or sequences) on a thread pool: result i fits targets[i] from
// inits[i]. A fit that fails (a diverging sample, non-finite targets) is reported in its own
// slot; the others are unaffected. `pool` may be null (runs on the caller).
std::vector<Expected<MarkerFitResult>> fitMarkersBatch(
    const BodyModel& model, const MarkerLayout& layout,
    const std::vector<std::vector<Eigen::Vector3d>>& targets, const std::vector<BodyPose>& inits,
    const MarkerFitOptions& options, ThreadPool* pool);

}  // namespace mojo::engine
