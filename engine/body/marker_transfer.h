// Transfers a marker layout from a source surface with known marker vertices (e.g. the CC BY
// SMPL-X template mesh of ../shared/reference/smpl-template-meshes with MoSh's SMPL-X ids) to
// another body model, by alignment:
//   1. the target body is posed into the source's rest pose: each upper arm, forearm and hand
//      turned onto the source's arm line, each thigh and shank onto its leg line (both lines
//      fitted to the source's vertices), so an A-pose body meets a T-pose mesh;
//   2. the source is scaled to the target's stature, placed on its soles and torso centre,
//      then refined by trimmed similarity ICP (Umeyama) against the posed target;
//   3. the source surface within patch_radius of each marker is aligned again, rigidly and on
//      its own (limb lengths and proportions differ), and the marker becomes the target vertex
//      nearest to its aligned source vertex.
// Frame of both: metres, Y up, +Z forward, +X = body left.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/io/error.h"

namespace mojo::engine {

struct MarkerTransferOptions {
  int icp_iterations = 20;
  double icp_trim = 0.1;       // share of the worst correspondences dropped each iteration
  double patch_radius = 0.08;  // metres: source surface around a marker aligned locally
  int patch_iterations = 10;   // rigid ICP iterations of each patch
  double max_residual = 0.06;  // metres: a marker farther from the target surface is refused
  Status validate() const;
};

struct MarkerTransferResult {
  MarkerLayout layout;            // the target's vertex ids, the source's names and order
  std::vector<double> residuals;  // [M] metres: aligned source marker to the chosen vertex
  BodyPose pose;                  // the pose of the target the markers were chosen on
  double icp_rms = 0;             // metres, the alignment's final RMS over kept pairs
};

Expected<MarkerTransferResult> transferMarkers(const std::vector<Eigen::Vector3d>& source_vertices,
                                               const MarkerLayout& source, const BodyModel& target,
                                               const MarkerTransferOptions& options = {});

}  // namespace mojo::engine
