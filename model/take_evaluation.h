// Long-horizon quality (docs/evaluation.md, "Takes"): a take of `seconds` continued from each of
// a set of clips (those the default split rules put in `split`), measured per segment
// (engine/metrics/take_metrics.h) beside the recording's own continuation where it has one.
// `mojo eval` runs it for a config with a "takes" object (app/cli/eval_takes.cpp).
// Torch-free interface.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "engine/metrics/take_metrics.h"
#include "model/prediction_kit.h"
#include "model/take_builder.h"

namespace mojo::model {

struct TakeEvalOptions {
  std::vector<std::string> inputs;   // clips, folders, globs (as mojo prepare)
  std::string split = "validation";  // "" = every clip
  int max_clips = 24;                // spread evenly over the sorted clips
  double from_seconds = 1.0;         // each take starts after this much of its clip (>= 1 s)
  double seconds = 20;               // of futures per take
  ContinueOptions pick;              // the rule (seconds is set from `seconds`)
  engine::TakeMetricsOptions metrics;
  std::string units = "auto";
  engine::Status validate() const;
};

struct TakeEvalClip {
  std::string path, category;   // category: engine/metrics/motion_category.h
  int from = 0;                 // frames of the clip before the take's first future
  engine::TakeStats take;       // the take's
  engine::TakeStats recording;  // the clip's own frames after `from` (segments it has)
  double seconds = 0;           // wall time of the take
};

struct TakeEvalResult {
  std::vector<TakeEvalClip> clips;
  std::vector<std::pair<std::string, std::string>> skipped;  // (clip, why)
};

// progress(done, total) after each clip.
engine::Expected<TakeEvalResult> evaluateTakes(const PredictionKit& kit,
                                               const PredictOptions& predict,
                                               const TakeEvalOptions& options,
                                               const std::function<void(int, int)>& progress = {},
                                               const std::atomic<bool>* cancel = nullptr);

}  // namespace mojo::model
