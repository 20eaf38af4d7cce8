// Training the CVAE (`mojo train`) and the DLow Q network (`mojo train-dlow`) on a dataset made by
// `mojo prepare` (docs/method.md sections 3-5). Torch-free interface: the app includes this, the
// LibTorch code lives in trainer.cpp; the configuration in train_config.h.
//
// A run writes into its folder: config.json (the resolved config and a summary of the data),
// log.csv (one row per epoch), loss.svg (the curves), checkpoint.pt + checkpoint.json (the latest
// state: weights, Adam state, epoch and step; written atomically every checkpoint_every epochs, at
// the end and on interruption), latest_model.pt (the checkpoint's weights without the optimizer,
// for sampling during a run) and model.pt + model.json (the final weights for sampling). A run
// started again on a folder with a checkpoint of the same config resumes exactly where it stopped
// (the shuffle order and the noise of every step are functions of the seed and the step).
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "engine/io/error.h"
#include "model/train_config.h"

namespace mojo::model {

struct TrainProgress {
  int epoch = 0, epochs = 0;  // epoch is 1-based while running
  long step = 0, steps_per_epoch = 0, batch_in_epoch = 0;
  std::map<std::string, double> terms;  // running means of the loss terms this epoch
  double windows_per_second = 0, eta_seconds = 0, lr = 0;
  bool epoch_done = false;                   // the last call of an epoch carries validation:
  std::map<std::string, double> validation;  // val_loss, diversity, ade, fde (metres)
};

struct TrainSummary {
  int epochs_done = 0;
  long steps = 0;
  bool interrupted = false;  // stopped by the cancel flag or max_steps (checkpoint written)
  bool resumed = false;
  int train_windows = 0, validation_windows = 0;
  // loop_locomotion_seconds: training sequences carried on, and the frames that added.
  int looped_sequences = 0;
  long looped_frames = 0;
  std::map<std::string, double> last_validation;
  double seconds = 0;
};

engine::Expected<TrainSummary> runTraining(
    const TrainConfig& config, const std::function<void(const TrainProgress&)>& progress = {},
    const std::atomic<bool>* cancel = nullptr);

}  // namespace mojo::model
