// Sampling K futures of a trained model for one history (`mojo sample`), without projection:
// the CVAE's prior N(0, I) on every latent band, or DLow's Q network on the lowest bands (mojo-
// method.md section 5). Deterministic for a seed. Torch-free interface (LibTorch in sampler.cpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::model {

struct ModelInfo {
  std::string path, kind;  // "cvae" or "dlow"
  std::string variant;     // the CVAE preset
  std::string representation, layout, body_model_hash;
  std::vector<std::string> marker_names;
  double fps = 15;
  int past_frames = 15, future_frames = 45, dims = 0;
  int dlow_bands = 0, dlow_samples = 0;  // 0 without DLow
  int latent_steps = 45, latent_dims = 16;
  // The median body size of the training windows (model/body_size.h), metres; 0 when the model
  // records none (no size normalisation). `mojo calibrate-size` adds it to an older model.
  double size_reference = 0;
  // Trained on windows scaled to that reference (TrainConfig::normalize_size): the network has
  // only seen bodies of that size, so inference without normalisation is off its training data.
  bool size_trained_normalized = false;
  std::string meta_json;
};

struct SampleOptions {
  int samples = 50;  // K; with DLow at most the Q network's K
  int bands = -1;    // L: bands driven by DLow (-1: all of the model's; 0: plain N(0, I))
  bool dlow = true;  // use the Q network when the model has one
  // Scale the history to the model's training body size and the futures back (model/
  // body_size.h); no effect on a model without a size reference.
  bool normalize_size = true;
  unsigned long seed = 0;
  engine::Status validate(const ModelInfo& info) const;
};

struct SampleSet {
  int samples = 0, frames = 0, dims = 0;
  std::vector<float> futures;  // [K, F, D] canonical frame, metres
  double size_scale = 1;       // r: the network saw the history scaled by it (body_size.h)
};

// What a CVAE does with a set of windows (`mojo model-info --diagnose`, docs/training.md): does
// it reconstruct them from its encoder's latents, what its prior samples do, and whether its
// futures keep moving. Errors are the method's whole-frame norms (metres); speeds are of the
// horizontal centroid of the frame's points (markers or joints), metres per second.
struct ModelDiagnosis {
  int windows = 0, samples = 0;
  std::vector<double> kl_per_band;  // [latent steps] mean KL of each band (per latent dim)
  double posterior_ade = 0, posterior_fde = 0;               // z = the encoder's mean
  double prior_ade = 0, prior_fde = 0, prior_diversity = 0;  // best of K, z ~ N(0, I)
  double zero_velocity_ade = 0, zero_velocity_fde = 0;       // the last observed frame held
  double history_speed = 0;                                  // over the last 5 observed frames
  // Per future second (frames [0, fps), [fps, 2 fps), ...): mean speed of the recording, of the
  // posterior reconstruction and of the prior samples.
  std::vector<double> recorded_speed, posterior_speed, prior_speed;
  std::vector<double> zero_latent_speed;  // z = 0, the prior's mean: what the history alone says
};

class Sampler {
 public:
  static engine::Expected<std::unique_ptr<Sampler>> load(const std::string& path);
  ~Sampler();
  const ModelInfo& info() const;
  // Refuses a model trained on another body model or marker layout (empty arguments skip that
  // check).
  engine::Status checkCompatible(const std::string& body_model_hash,
                                 const std::string& layout) const;
  // history: [P * D] (canonical frame, metres). Non-finite values are refused.
  engine::Expected<SampleSet> sample(const std::vector<float>& history,
                                     const SampleOptions& options) const;
  // Mean |mu| per latent band of the CVAE's encoder over windows [N, P + F, D] (the latent
  // spectrum of the paper's appendix).
  engine::Expected<std::vector<double>> latentSpectrum(const std::vector<float>& windows,
                                                       int n) const;
  // The CVAE's diagnosis over windows [N, P + F, D] with K prior samples each.
  engine::Expected<ModelDiagnosis> diagnose(const std::vector<float>& windows, int n, int samples,
                                            unsigned long seed) const;

 private:
  Sampler();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mojo::model
