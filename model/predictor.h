// MOJO end to end (docs/method.md section 6): K futures of a marker history with recursive
// projection. The body shape is estimated from the observed frames (engine/fit/
// marker_shape_fit.h), the network runs step by step, and with projection on, after every step
// the body is fitted to every sample's predicted markers (all samples on a thread pool, warm-
// started from the sample's previous fit) and the fitted body's markers are fed back as the next
// step's input. Deterministic for a seed; a progress callback per step; cooperative cancellation;
// a fit that fails for one sample is reported for that sample (it continues unprojected).
// Joints models (representation "joints", docs/method.md section 8) are projected the same way:
// the body is fitted to the 22 predicted joints (the body's joints 0..21) and its joints are fed
// back; their "markers" below are then the 22 joints. Torch-free interface.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/body/body_model.h"
#include "engine/body/marker_layout.h"
#include "engine/body/smpl_skeleton.h"
#include "engine/fit/marker_fit.h"
#include "engine/io/error.h"
#include "model/sampler.h"

namespace mojo::model {

struct PredictOptions {
  int samples = 50;  // K
  int bands = -1;    // L for DLow (-1: the model's; 0: N(0, I) everywhere)
  bool dlow = true;
  bool projection = true;
  // Contacts in the projection fit (engine/fit/marker_fit.h, MarkerFitOptions::contacts; our
  // addition to the paper's projection): hands and forearms pushed out of the torso and the body
  // kept above the floor (canonical z = 0). Marker models only; with projection or
  // fit_unprojected. `mojo eval` runs leave it off unless a run asks ("contacts": true).
  bool contacts = true;
  // With projection off: still fit a body to every output frame (for display and export) without
  // feeding it back; the markers stay the network's.
  bool fit_unprojected = false;
  // Call `partial` (predict's argument) with the result so far every this many decoder steps.
  int partial_every = 5;
  unsigned long seed = 0;
  int threads = 0;  // fitting threads (0 = all cores)
  // Nice increment (0..19) of the fitting threads other than the calling one: the Studio uses
  // 10, so its viewport keeps the cores while futures are fitted on them between frames.
  int fit_thread_nice = 0;
  // Scale the history to the model's training body size for the network and its outputs back
  // (model/body_size.h; our addition); no effect on a model without a size reference.
  bool normalize_size = true;
  int shape_frames = 8;  // observed frames used to estimate the shape (spread, the last included)
  // The projection fit (also used for the shape estimate on the observed frames). `mojo predict`
  // sets the learned prior (assets/prior) with weight 1e-3 and limit weight 0.1.
  engine::MarkerFitOptions fit;
  engine::Status validate(const ModelInfo& info) const;
};

// An immutable result (shared as shared_ptr<const PredictionResult>). Canonical frame of the
// history's first frame (Z up, metres); body parameters in the body model frame, which is the
// canonical frame turned Y up ((x, y, z) -> (x, z, -y)).
struct PredictionResult {
  int samples = 0, frames = 0, markers = 0, joints = engine::kBodyJoints, body_joints = 0,
      shapes = 0;
  std::vector<float> marker_positions;  // [K, F, M, 3] the output (projected when projection is on)
  std::vector<float> raw_markers;       // [K, F, M, 3] the network's outputs before projection
  std::vector<float> joint_positions;   // [K, F, 22, 3] of the fitted bodies (projection on)
  std::vector<float> poses;             // [K, F, 3 J] axis-angles of the fitted bodies
  std::vector<float> translations;      // [K, F, 3]
  std::vector<double> betas;            // [S] estimated from the history
  std::vector<float> residuals;         // [K, F] marker (joints models: joint) RMSE of each fit, m
  std::vector<float> history_poses;     // [P, 3 J] the history fitted with `betas`
  std::vector<float> history_translations;  // [P, 3]
  int frames_ready = 0;  // frames computed so far (= frames when the result is complete)
  bool hasBodies() const { return !poses.empty(); }
  std::vector<std::string> sample_errors;  // [K] "" or why the sample's projection stopped
  double history_fit_rmse = 0;             // metres, of the shape estimate on the history
  double size_scale = 1;  // r: the network saw the history scaled by it (model/body_size.h)
  double seconds_shape = 0, seconds_network = 0, seconds_fitting = 0;
  PredictOptions options;
};

// The bodies of the observed frames when the caller knows them (a take continued from the body
// it kept, model/take_builder.h): the shape is not estimated from the history but taken, and
// every sample's projection starts from the last observed pose, so a kept future continues the
// body it follows without a pop. Body model frame of the history's canonical frame (Y up).
struct ObservedBodies {
  std::vector<double> betas;            // [S]
  std::vector<engine::BodyPose> poses;  // [P] one per observed frame (their betas are ignored)
};

// The marker layout a model file was trained with ("CMU41", "SSM2_67"), read from its metadata
// (torch-free callers pick the layout file before Predictor::load).
engine::Expected<std::string> modelLayoutName(const std::string& model_path);

class Predictor {
 public:
  // The body model and layout must be the ones the model was trained with (hash and name); a
  // joints model needs no layout (`layout` is not used). Ownership: the layout is copied; the
  // body is not (a 13,380-vertex model): the caller keeps it alive as long as the Predictor, as
  // StudioModel does by owning both. PredictOptions::fit.pose_prior likewise points at a prior
  // the caller owns for the duration of predict().
  static engine::Expected<std::unique_ptr<Predictor>> load(const std::string& model_path,
                                                           const engine::BodyModel& body,
                                                           const std::string& body_hash,
                                                           const engine::MarkerLayout& layout);
  ~Predictor();
  const ModelInfo& info() const;
  // history: [P * 3M] markers, canonical frame. progress(step, steps) after every decoder step;
  // partial(result so far, frames_ready < frames) every options.partial_every steps. observed:
  // the history's bodies when known (ObservedBodies; null: estimated from the markers).
  using PartialCallback = std::function<void(std::shared_ptr<const PredictionResult>)>;
  engine::Expected<std::shared_ptr<const PredictionResult>> predict(
      const std::vector<float>& history, const PredictOptions& options,
      const std::function<void(int, int)>& progress = {}, const std::atomic<bool>* cancel = nullptr,
      const PartialCallback& partial = {}, const ObservedBodies* observed = nullptr) const;

 public:
  struct Impl;  // model/predictor.cpp

 private:
  Predictor();
  std::unique_ptr<Impl> impl_;
};

}  // namespace mojo::model
