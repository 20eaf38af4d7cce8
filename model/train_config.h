// The configuration of a training run (`mojo train`, `mojo train-dlow`; docs/training.md):
// every field with its default and meaning, its validation, and its JSON form (config files and
// the run's config.json). Torch-free.
#pragma once

#include <string>

#include "engine/io/error.h"
#include "engine/util/option_table.h"
#include "model/cvae_options.h"
#include "model/dlow_options.h"

namespace mojo::model {

struct TrainConfig {
  std::string kind = "cvae";  // "cvae" or "dlow"
  std::string dataset;        // a `mojo prepare` .npz
  std::string representation =
      "CMU41";  // a marker layout of the dataset, "joints", or "joints+LAYOUT"
  std::string train_split = "train", validation_split = "validation";
  bool use_mirrored = true;  // mirrored windows of the dataset, if any
  // Random windows: also draw from the dataset's body-shape copies (mojo prepare
  // --shape-copies), if any.
  bool use_shape_copies = true;
  // Training windows: "random" = drawn anew every epoch at random start frames (and time
  // scales) from the dataset's sequences; "fixed" = the dataset's windows; "auto" = random when
  // the dataset holds sequences. Validation always uses the dataset's fixed windows.
  std::string windows = "auto";
  int windows_per_epoch = 0;  // random: windows per epoch (0 = as many as the fixed ones)
  double time_scale_min = 1, time_scale_max = 1;  // random: time-scale augmentation range
  // Random windows: per-source weights, "PATTERN=W[,PATTERN=W...]" (model/source_weights.h):
  // a frame of a clip whose path matches PATTERN is drawn W times as often ("" = uniform).
  std::string source_weights;
  // Random windows: clips of the training split that end while the performer walks or runs are
  // carried on past the end of their last whole gait cycle by this many seconds of that cycle,
  // repeated (engine/motion/locomotion_loop.h); 0 = off, else 1 to 30.
  double loop_locomotion_seconds = 0;
  // Ours (docs/training.md, "Body size"): every window, training and validation, is scaled by
  // r = the training windows' median body size / its history's size (body_size.h), so the
  // networks only ever see bodies of one size; inference scales by the same reference. Kind
  // dlow must match its CVAE's. Off = the paper's data.
  bool normalize_size = false;
  std::string variant = "mojo";       // CVAE preset (cvae_options.h); `cvae` overrides fields
  std::string cvae_overrides = "{}";  // JSON object of CvaeOptions fields
  DlowOptions dlow;                   // kind "dlow"
  std::string cvae_model;             // kind "dlow": the trained CVAE (model.pt), frozen
  int epochs = 500;
  int batch = 64;
  double lr = 1e-3;           // 1e-4 for DLow (the paper)
  int lr_fixed_epochs = 100;  // constant, then linear decay to lr / (epochs - fixed + 1)
  // kind cvae: KL warm-up, the KLD's weight rising linearly from 0 to the CVAE's kld_weight over
  // the first this many epochs, step by step (kldWarmupScale); 0 = the full weight from the start.
  int kld_warmup_epochs = 0;
  unsigned long seed = 1;
  int threads = 0;             // 0 = all cores
  std::string device = "cpu";  // "cpu" or "cuda" (a CUDA build of LibTorch)
  int checkpoint_every = 10;   // epochs
  // > 0: every this many epochs the model (weights only, like latest_model.pt) is also kept as
  // OUT/epochs/epoch_N.pt (N = epochs done), for choosing an epoch on validation afterwards.
  int keep_every = 0;
  int metrics_every = 10;    // epochs between validation sampling metrics (0 = never)
  int metrics_samples = 50;  // K of those metrics
  long max_steps = 0;  // stop (checkpointed, resumable) after this many steps in total; 0 = none
  // Data-parallel training (model/distributed.h): this process is `rank` of `world_size`, the
  // group meets at `master` ("HOST:PORT", served by rank 0). Each global batch of `batch`
  // windows is split over the processes; rank 0 validates, logs and writes the files. Not part
  // of the resume key: a run may resume with another number of processes.
  int world_size = 1, rank = 0;
  std::string master = "127.0.0.1:29500";
  std::string out;  // the run folder
  // Replace the files of a finished or foreign run in `out` (mojo train --force); a checkpoint of
  // the same configuration is resumed either way. Not a config field.
  bool force = false;

  engine::Status validate() const;
  std::string toJson() const;
  // A JSON config file: every field optional except dataset (and cvae_model for dlow); unknown
  // fields are errors naming them.
  static engine::Expected<TrainConfig> fromJson(const std::string& text, const std::string& name);
  static engine::Expected<TrainConfig> load(const std::string& path);
};

// Every field of a config, declared once (engine/util/option_table.h): its JSON key, range and
// help; `mojo train`'s overriding flags come from it too. toJson adds time_scale, cvae, dlow.
const engine::OptionTable<TrainConfig>& trainConfigTable();

// The factor of the CVAE's KLD weight at step `step` (0-based, counted over the whole run) of a
// run with `steps_per_epoch` steps an epoch: (step + 1) / (kld_warmup_epochs x steps_per_epoch),
// at most 1; 1 without a warm-up.
double kldWarmupScale(const TrainConfig& config, long step, long steps_per_epoch);

}  // namespace mojo::model
