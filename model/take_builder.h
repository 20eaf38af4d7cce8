// Making a take (engine/export/take_file.h): the clip up to a start frame, then futures chosen
// one after another, each predicted from the end of what was kept. The next history is the
// take's last P frames (the kept bodies' markers, in the canonical frame of the first of them),
// and the prediction starts from the kept bodies themselves (ObservedBodies: their shape, the
// last pose warm-starting every sample's projection), so positions and velocities run on across
// a seam. `mojo continue` chains by a rule (pickSample); the Studio's Keep appends the future a
// person chose. Torch-free interface.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "engine/export/take_file.h"
#include "engine/motion/canonical_frame.h"
#include "engine/motion/motion_dataset.h"
#include "model/predictor.h"

namespace mojo::model {

// The clip's first `from` frames (the dataset fps) as a take: its retargeted bodies, their
// markers of layout `layout_index` and joints, in the world (Y up, the clip's floor at y = 0).
// `d` holds one clip's windows and sequence (engine/fit/clip_windows.h); from >= 1.
engine::Expected<engine::Take> takeFromClip(const engine::MotionDataset& d,
                                            const engine::BodyModel& body, int layout_index,
                                            int from);

// The history a take continues from: its last P frames.
struct TakeHistory {
  engine::CanonicalFrame frame;  // of the first history frame (world Z up, floor z = 0)
  std::vector<float> markers;    // [P * M * 3] canonical frame, metres
  double fps = 15;               // the take's
  ObservedBodies bodies;         // the kept bodies, body model frame of the canonical frame
  // World (Y up) -> the canonical frame turned Y up: c = A w + b.
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};
engine::Expected<TakeHistory> takeHistory(const engine::Take& take, const engine::BodyModel& body,
                                          int past_frames);

// Appends the first `frames` frames of sample k of `r` (predicted from `h`, projection on) to
// the take, a seam at its old end; the bodies turned into the world.
engine::Status appendFuture(engine::Take* take, const TakeHistory& h, const engine::BodyModel& body,
                            const PredictionResult& r, int sample, int frames);

// How `mojo continue` chooses among the K futures of a step (docs/studio.md, "Make a take").
enum class PickRule {
  // Of the more typical 80 % of the futures (kTypical's score), the one whose mean horizontal
  // speed (of the markers' centroid) is nearest the pace: the take keeps the pace it had when
  // continuing began unless every future changes it (the default without a goal: the medoid
  // alone drifts to the slowest futures).
  kSteady,
  kTypical,  // the medoid: the future nearest (mean marker distance) to all the others
  kGoal,     // the future whose pelvis ends nearest the goal (horizontally)
  kRandom,   // uniform, from the step's seed
  kFirst,    // sample 1
};
// steady|typical|goal|random|first
engine::Expected<PickRule> parsePickRule(const std::string& name);
const char* pickRuleName(PickRule rule);

struct ContinueOptions {
  double seconds = 10;        // how much motion to add, seconds (1 frame to one hour)
  int keep_frames = 0;        // frames of each chosen future kept before predicting again (0: all)
  std::string pick = "auto";  // a PickRule name, or auto: goal with a goal, else steady
  // kSteady's pace, m/s; < 0: the take's last second when continuing begins.
  double pace = -1;
  bool has_goal = false;
  double goal_x = 0, goal_z = 0;  // world metres on the floor (Y up: the X-Z plane)
  engine::Status validate(int future_frames) const;
  PickRule rule() const;  // after validate()
};

// One kept future: where it begins, what was drawn and why it was chosen.
struct TakeStep {
  int seam = 0;            // the take's frame where it begins
  unsigned long seed = 0;  // of the prediction (options.seed + step index)
  int sample = 0;          // 0-based, of K
  PickRule rule = PickRule::kSteady;
  // steady: |future speed - pace| (m/s); typical: mean marker distance to the others
  // (m); goal: metres to the goal; random, first: 0.
  double score = 0;
  double seconds_predict = 0;  // wall time of the prediction
};

// The mean horizontal speed of the markers' centroid over the take's last `frames` frames, m/s.
double takePace(const engine::Take& take, int frames);

// Sample index by the rule over the first `frames` frames (futures whose projection failed are
// passed over unless all failed); *score as in TakeStep.
int pickSample(const PredictionResult& r, const TakeHistory& h, const ContinueOptions& o,
               PickRule rule, int frames, unsigned long seed, double* score);

// Adds options.seconds of futures to the take, step by step (K = predict.samples, the seed of
// step i = predict.seed + i). progress(frames added, frames wanted).
engine::Expected<std::vector<TakeStep>> continueTake(
    const Predictor& predictor, const engine::BodyModel& body, const PredictOptions& predict,
    const ContinueOptions& options, engine::Take* take,
    const std::function<void(int, int)>& progress = {}, const std::atomic<bool>* cancel = nullptr);

}  // namespace mojo::model
