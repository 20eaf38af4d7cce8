// Body shape from observed markers (prediction estimates the shape from the history, never from
// ground truth): per-frame pose fits with the mean shape (fitMarkers, the first frame from a rigid
// alignment of the rest body's markers, so any heading works), then Levenberg-Marquardt over the
// shape and every frame's pose together, the frames' pose blocks eliminated by the Schur
// complement; Gaussian priors on beta and on the body joints' rotations.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/fit/marker_fit.h"
#include "engine/io/error.h"

namespace mojo::engine {

struct MarkerShapeFitOptions {
  int rounds = 4;                    // 6 x rounds joint LM iterations at most
  double shape_prior_weight = 1e-6;  // on |beta|^2 per frame, against m^2 marker residuals
  MarkerFitOptions pose;             // the per-frame fits
  Status validate() const;
};

struct MarkerShapeFitResult {
  std::vector<double> betas;
  std::vector<BodyPose> poses;  // one per frame
  double rmse = 0;              // metres, over all frames' markers
};

// frames: [F][M] marker positions (model frame, metres), F >= 1.
Expected<MarkerShapeFitResult> fitMarkerShape(
    const BodyModel& model, const MarkerLayout& layout,
    const std::vector<std::vector<Eigen::Vector3d>>& frames,
    const MarkerShapeFitOptions& options = {});

// The rest body (given betas) rigidly aligned to one frame of markers (Kabsch over all markers).
BodyPose alignedRestPoseToMarkers(const BodyModel& model, const MarkerLayout& layout,
                                  const std::vector<Eigen::Vector3d>& targets,
                                  const std::vector<double>& betas);

}  // namespace mojo::engine
