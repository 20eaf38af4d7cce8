// The steps of buildMakeHumanBody (engine/body/makehuman_body.cpp) shared by its files: the
// converted inputs, the phenotype samples and target basis, the PCA shape space
// (makehuman_shape_space.cpp) and the sparse joint regressor (makehuman_regressor.cpp). Metres,
// the MakeHuman frame (Y up, +Z forward, +X the body's left). Internal to the build.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "engine/body/makehuman_body.h"
#include "engine/body/makehuman_files.h"
#include "engine/io/error.h"

namespace mojo::engine::makehuman {

constexpr double kDecimetre = 0.1;  // MakeHuman units -> metres

// A joint position as a linear function of the full mesh's vertices: (vertex, coefficient).
using LinearPoint = std::vector<std::pair<int, double>>;

// The files of the makehuman_cc0 folder, parsed (MakeHuman units).
struct Inputs {
  MakeHumanMesh mesh;
  std::vector<MakeHumanTarget> targets;
  MakeHumanSkeleton skeleton;
  MakeHumanWeights weights;
  int body_vertices = 0;
};

// Target weights of the sampled adult phenotypes: the first `samples` columns feed the PCA, the
// last `check_samples` measure the regressor.
struct PhenotypeSamples {
  Eigen::MatrixXd W;      // [T_all, N + C], every target
  std::vector<int> used;  // [T], targets with a weight in some sample and offsets
};

// The base mesh and the used targets' offsets, metres: shapes = base + D w, joints = base_j + DJ w.
struct TargetBasis {
  Eigen::MatrixXd D, DJ;         // body-vertex offsets [3V, T], joint offsets [3J, T]
  Eigen::VectorXd base, base_j;  // base body vertices [3V], base joints [3J]
};

// The PCA's result: the mean body and S components of one SD each, for vertices and joints.
struct ShapeSpace {
  Eigen::MatrixXd Wu;            // [T, N] the PCA samples' weights of the used targets
  Eigen::VectorXd lambda;        // [T] component variances, largest first
  Eigen::MatrixXd dirs, jdirs;   // [3V, S], [3J, S]
  Eigen::VectorXd mean, mean_j;  // [3V], [3J]
};

// Samples the adult phenotypes (options.samples for the PCA, then options.check_samples) and
// their target weights.
Expected<PhenotypeSamples> samplePhenotypes(const Inputs& in, const MakeHumanBuildOptions& options);

// The base mesh and the used targets' offsets; joint_points: the joints over the full mesh.
TargetBasis targetBasis(const Inputs& in, const std::vector<LinearPoint>& joint_points,
                        const std::vector<int>& used, int V);

// The PCA over the first N samples, S components kept.
Expected<ShapeSpace> shapeSpacePca(const PhenotypeSamples& p, const TargetBasis& b, int N, int S);

// Soles at y = 0 and each component's sign fixed (the build is deterministic).
void groundAndOrientComponents(ShapeSpace* sp, int V, int J);

// Variance explained and statures of the shape space and the population into st.
void measureShapeSpace(const ShapeSpace& sp, const TargetBasis& b, int V, int N,
                       MakeHumanBuildStats* st);

// The sparse joint regressor [J, V] row-major from the body vertices, weights [V, J] deciding
// which vertices a joint may use; its error over the shape space into st.
Expected<std::vector<double>> jointRegressor(const ShapeSpace& sp,
                                             const std::vector<double>& weights,
                                             const MakeHumanBuildOptions& options, int V, int J,
                                             MakeHumanBuildStats* st);

// The regressor's error on the held-out phenotypes (samples N .. N + C) into st.
void measureRegressorOnHeldOut(const std::vector<double>& regressor, const PhenotypeSamples& p,
                               const TargetBasis& b, int N, int C, int V, int J,
                               MakeHumanBuildStats* st);

}  // namespace mojo::engine::makehuman
