// `mojo body build --makehuman DIR`: converts the CC0 MakeHuman hm08 body
// (../shared/data/body/makehuman_cc0, its SOURCE.md) into an SMPL-H-like model in the npz
// layout of body_model_file.h.
//
// - Mesh: the skin group only (13,380 vertices), quads split into triangles, UVs kept; metres,
//   Y up, +Z forward, +X body left, the mean body's soles at y = 0. Rest pose: MakeHuman's
//   A pose (arms 48 degrees below horizontal, elbows bent 43 degrees), kept because re-posing
//   the mesh to a T pose would bake linear-blend-skinning artefacts (no pose correctives exist)
//   into the template, and arms-down poses, the common case in mocap, deform least from it.
// - Joints: the 22 SMPL body joints and SMPL-H's 15 per hand (52), placed at the default rig's
//   joint cubes (SOURCE.md 7.4); every rig bone's weights go to the joint of its nearest driving
//   ancestor, merged and normalised per vertex.
// - Shape space: a PCA of adult phenotypes sampled by the MakeHuman macro rules
//   (makehuman_phenotype.h), in standard-deviation units (beta = 1 is one SD along a component),
//   computed exactly in target-weight space; the mean is the population's average adult.
// - Joint regressor: sparse, from the body vertices around each joint, fitted so that it
//   reproduces the cube joints over the whole shape space (mean and every component).
#pragma once

#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/makehuman_phenotype.h"
#include "engine/io/error.h"
#include "engine/util/option_table.h"

namespace mojo::engine {

struct MakeHumanBuildOptions {
  int num_shapes = 16;            // shape components kept
  int samples = 4000;             // sampled adult phenotypes for the PCA
  int check_samples = 200;        // further phenotypes to measure the regressor on
  std::uint64_t seed = 1;         // sampling seed (the build is deterministic)
  int regressor_vertices = 128;   // body vertices per joint in the sparse regressor
  double regressor_ridge = 1e-7;  // pull towards equal weights, m^2
  AdultPopulation population;
  Status validate() const;
};
// Its fields but the population, declared once (engine/util/option_table.h): ranges, `mojo body
// build` flags.
const OptionTable<MakeHumanBuildOptions>& makeHumanBuildOptionTable();

// What the build measured (the report printed by `mojo body build`).
struct MakeHumanBuildStats {
  int targets_used = 0;                    // targets with a non-zero weight in some sample
  std::vector<double> variance_explained;  // cumulative, per kept component
  double mean_stature = 0;                 // metres, the template
  std::vector<double> stature_minus3, stature_plus3;  // per component, beta_k = -3 / +3
  double population_stature_p1 = 0, population_stature_p99 = 0;
  double regressor_rms_shape_space = 0;  // metres: RMS over beta ~ N(0, I), all joints
  double regressor_max_shape_space = 0;  // metres: worst joint's RMS
  double regressor_mean_phenotypes = 0;  // metres: mean over check phenotypes and joints
  double regressor_max_phenotypes = 0;   // metres: worst joint on any check phenotype
  std::string regressor_worst_joint;     // the joint of regressor_max_phenotypes
};

struct MakeHumanBody {
  BodyModelArrays arrays;
  MakeHumanBuildStats stats;
  std::vector<std::string> report;
};

// dir: the makehuman_cc0 folder (3dobjs/, targets/, rigs/default/, mesh_metadata/).
Expected<MakeHumanBody> buildMakeHumanBody(const std::string& dir,
                                           const MakeHumanBuildOptions& options = {});

// The 52 joints: SMPL's 22 body joints, then per hand (left, right) index, middle, pinky, ring,
// thumb, each 1-3 (SMPL-H order).
const std::vector<std::string>& smplhJointNames();
const std::vector<int>& smplhParents();

}  // namespace mojo::engine
