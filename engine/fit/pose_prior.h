// A pose prior that needs no licensed file: a Gaussian per joint on its axis-angle (radians),
// learned from fitted training poses, plus soft joint-angle limits (per-component ranges of the
// training poses widened by a margin). Stored as JSON; turned into the solver's per-joint terms.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/fit/skinned_point_solver.h"
#include "engine/io/error.h"

namespace mojo::engine {

struct PosePriorLearnOptions {
  double limit_quantile = 0.001;  // limits at this quantile and 1 - it of each component
  double limit_margin = 0.15;     // radians added outside those quantiles
  double variance_floor = 1e-3;   // rad^2 added to the covariance diagonal (never singular)
  Status validate() const;
};

struct PosePrior {
  std::string body_model;                     // name or hash of the body the poses belong to
  std::string source;                         // what it was learned from
  int samples = 0;                            // poses learned from
  std::vector<Eigen::Vector3d> mean;          // [J] radians
  std::vector<Eigen::Matrix3d> covariance;    // [J] rad^2
  std::vector<Eigen::Vector3d> lower, upper;  // [J] radians

  int numJoints() const { return static_cast<int>(mean.size()); }
  // Solver terms: weight * Mahalanobis^2 and limit_weight outside the limits, for `joints`
  // (others get zero terms). Joint 0 (global orientation) never gets a term.
  std::vector<JointPriorTerm> terms(double weight, double limit_weight,
                                    const std::vector<int>& joints) const;
  // Mahalanobis distance of one joint's axis-angle.
  double mahalanobis(int joint, const Eigen::Vector3d& theta) const;
};

// An isotropic prior at zero with precision 1 (the weight alone sets its strength).
std::vector<JointPriorTerm> isotropicPriorTerms(int num_joints, const std::vector<double>& weight);

// poses: each [3 J] axis-angles. Needs at least 10 poses.
Expected<PosePrior> learnPosePrior(const std::vector<std::vector<double>>& poses,
                                   const PosePriorLearnOptions& options = {});

Status savePosePrior(const PosePrior& prior, const std::string& path);
Expected<PosePrior> loadPosePrior(const std::string& path);

}  // namespace mojo::engine
