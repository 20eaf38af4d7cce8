// The evaluation behind `mojo eval` (docs/evaluation.md) as a library: every configured run (a
// model with its prediction options, or a trivial baseline of engine/metrics/baselines.h)
// predicts K futures for every unmirrored window of a dataset split, and each run's metrics are
// averaged over the windows: Diversity, ADE, FDE, MMADE, MMFDE, FSE, body deformation, foot
// skating, bone deformation, ratios to zero velocity, travel, CMD, APD against the multimodal
// ground truth, penetration of the fitted bodies, and the same per motion category. The ground
// truth's own deformation, skating, bone deformation and penetration are measured once.
// The CLI (app/cli/eval_command.cpp) parses the config and prints the report; nothing here
// prints. Torch-free interface.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/fit/marker_fit.h"
#include "engine/io/error.h"
#include "engine/motion/motion_dataset.h"
#include "model/sampler.h"

namespace mojo::model {

// One run of an evaluation: a model or a baseline.
struct EvalRun {
  std::string name;
  std::string model;     // model file ("" for a baseline)
  std::string baseline;  // a baseline's name ("" for a model)
  std::string layout;    // a baseline's markers ("" = the first model run's, else the dataset's)
  bool projection = false;
  // PredictOptions::contacts (projection fits with contacts); off: the paper's projection.
  bool contacts = false;
  // PredictOptions::normalize_size (the network at its training body size; model/body_size.h).
  bool normalize_size = true;
  bool dlow = true;
  int bands = -1;  // -1 = the model's L
  bool prior = true;
  double prior_weight = engine::kLearnedPriorWeight;
  bool isBaseline() const { return !baseline.empty(); }
};

struct EvalOptions {
  std::string dataset;  // a `mojo prepare` file
  std::string split = "validation";
  int samples = 50;  // K
  unsigned long seed = 0;
  // Sampling seeds seed, seed + 1, ..., seed + seeds - 1: a model run is evaluated with each and
  // its numbers are the means over them (averageOverSeeds); baselines are deterministic and run
  // once. 1-100.
  int seeds = 1;
  int windows = 0;              // the first N windows only (0 = all)
  int threads = 0;              // fitting threads (0 = all cores)
  bool measure_joints = false;  // Diversity to FSE on the 22 joints instead of the markers
  // Penetration is measured on every this many-th future frame of every fitted sample (3: 15 of
  // 45 frames, 5 per second at 15 fps).
  int penetration_frame_stride = 3;
  std::vector<EvalRun> runs;
  engine::Status validate() const;  // names unique, K 1-1000, counts >= 0, baselines known
};

// The future travel of one window (metres, horizontal, 3 s).
struct EvalWindowTravel {
  int window = 0;
  std::string clip, category;
  double recorded = 0, median = 0, p25 = 0, p75 = 0;
};

// A run's numbers over the windows of one motion category (engine/metrics/motion_category.h).
struct EvalCategory {
  int windows = 0;
  double ade = 0, fde = 0;                        // means over the category's windows
  double travel_recorded = 0, travel_median = 0;  // metres, means
  // Metres: the mean over the category's windows of the samples' interquartile range of travel
  // (p75 - p25), and the correlation over its windows between the recording's travel and the
  // samples' median (0 with fewer than 3 windows or no variation): whether the futures' travel
  // follows the motion being continued within the category.
  double travel_spread = 0, travel_correlation = 0;
  double cmd = 0;  // BeLFusion's CMD against the category's ground truth (m per frame)
  double motion = 0, motion_truth = 0;  // mean motion per frame of samples and truth (m/frame)
};

struct EvalRunResult {
  EvalRun run;
  ModelInfo info;  // of the model ("baseline" kind for a baseline)
  bool projection = false, contacts = false, dlow = false;
  bool normalize_size = false;  // the model records a size reference and the run used it
  int bands = -1;
  // Means over the windows. Always: diversity, ade, fde, mmade, mmfde, fse, zero_velocity_ade,
  // zero_velocity_fde, ade_vs_zero_velocity, fde_vs_zero_velocity, travel_recorded,
  // travel_median, travel_correlation, travel_spread, travel_spread_correlation (of the
  // samples' interquartile range of travel with the recording's travel, over windows),
  // moving_windows (and moving_travel_recorded /
  // _median / _ratio when there are moving windows), cmd, apd_truth, apde. With markers:
  // def_head, def_upper, def_lower (m), skating. With joints: bdf. With fitted bodies:
  // self_penetration, ground_penetration (shares of frames), ground_depth (m).
  std::map<std::string, double> metrics;
  bool has_deformation = false, has_skating = false, has_bdf = false, has_penetration = false;
  std::vector<EvalWindowTravel> travel;
  std::map<std::string, EvalCategory> categories;
  double seconds_per_window = 0;
  // With several sampling seeds: each seed's ADE and FDE (the metrics above are the means).
  std::vector<double> seed_ade, seed_fde;
};

// One run evaluated with several seeds -> one result: every metric, category number, window
// travel and timing is the mean over the seeds; seed_ade / seed_fde list each seed's, and
// metrics ade_seed_sd / fde_seed_sd hold their standard deviation (ddof 0). `seeds` non-empty,
// all of one run.
EvalRunResult averageOverSeeds(const std::vector<EvalRunResult>& seeds);

// The ground truth's own deformation and skating (on the first marker run's layout; absent when
// no run measures markers), bone deformation and penetration (of the dataset's fitted bodies).
struct EvalGroundTruth {
  std::map<std::string, double> metrics;  // bdf, self_penetration, ground_penetration,
                                          // ground_depth; def_head/upper/lower, skating
  bool has_markers = false;
};

class Evaluation {
 public:
  // Validates the options, loads every run's model information and the dataset, and checks
  // every model against the dataset (window lengths, frame rate, layouts); predicts nothing.
  static engine::Expected<std::unique_ptr<Evaluation>> load(const EvalOptions& options);
  ~Evaluation();
  // What the options ask that cannot be done (a usage error): the split is not in the dataset, a
  // baseline's layout is missing, a joints model measured on markers, prediction options the
  // model refuses. Checked for every run before any runs.
  engine::Status checkRuns() const;

  const EvalOptions& options() const;
  const engine::MotionDataset& dataset() const;
  const std::vector<int>& windows() const;  // the evaluated window indices

  // Run `run` (an index into options().runs) on every window; progress(window, windows). The
  // first call loads the dataset's body (engine/util/assets.h bodyFor) and its pose prior.
  // seed_offset: sample with options().seed + seed_offset.
  engine::Expected<EvalRunResult> evaluate(std::size_t run,
                                           const std::function<void(int, int)>& progress = {},
                                           unsigned long seed_offset = 0);
  // After the runs (the marker layout of the first marker run evaluated).
  EvalGroundTruth groundTruth() const;

 public:
  struct Impl;  // model/evaluation_impl.h

 private:
  Evaluation();
  std::unique_ptr<Impl> impl_;
};

}  // namespace mojo::model
