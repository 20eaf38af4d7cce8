// The Studio's worker thread: the UI posts jobs (load a model, open a clip, predict) with a
// generation number and never waits; the worker runs one at a time, a newer job of the same kind
// cancels the running one and replaces a queued one, and results come back as snapshots the UI
// polls each frame (architecture rule 9). Exceptions never cross the thread boundary.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/studio/clip_document.h"
#include "app/studio/studio_model.h"

namespace mojo::app {

enum class JobKind { kLoadModel, kLoadClip, kPredict };

struct WorkerEvent {
  JobKind kind = JobKind::kPredict;
  std::uint64_t generation = 0;
  bool done = false;        // false: progress or a partial result
  std::string error;        // set when the job failed (done = true)
  int step = 0, steps = 0;  // progress
  std::shared_ptr<const StudioModel> model;
  std::shared_ptr<const ClipDocument> document;
  std::shared_ptr<const model::PredictionResult> prediction;  // partial until done
  double seconds = 0;
};

class PredictionWorker {
 public:
  PredictionWorker();
  ~PredictionWorker();  // cancels and joins
  PredictionWorker(const PredictionWorker&) = delete;
  PredictionWorker& operator=(const PredictionWorker&) = delete;

  std::uint64_t loadModel(const StudioModelPaths& paths);
  // How the clip is read: amass_model (the body model file AMASS .npz clips need), units and
  // source_fps (mojo info's --units and --fps); the window lengths come from the model.
  std::uint64_t loadClip(std::shared_ptr<const StudioModel> model, const std::string& path,
                         const engine::PrepareOptions& reading = {});
  // history: [P * M * 3] canonical frame (the clip's, or an edited one).
  // observed: the history's bodies to continue from (model/predictor.h), or none (the shape is
  // estimated from the markers).
  std::uint64_t predict(std::shared_ptr<const StudioModel> model, std::vector<float> history,
                        const model::PredictOptions& options,
                        std::optional<model::ObservedBodies> observed = std::nullopt);
  void cancel(JobKind kind);

  // Events since the last call, oldest first (called by the UI thread every frame).
  std::deque<WorkerEvent> poll();
  bool busy() const;

 private:
  struct Job {
    JobKind kind;
    std::uint64_t generation;
    std::function<void(Job&)> run;
    std::shared_ptr<std::atomic<bool>> cancel;
  };
  std::uint64_t post(JobKind kind, std::function<void(Job&)> run);
  void publish(WorkerEvent e);
  void loop();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> queue_;
  std::deque<WorkerEvent> events_;
  std::shared_ptr<std::atomic<bool>> running_cancel_;
  JobKind running_kind_ = JobKind::kPredict;
  bool running_ = false, stop_ = false;
  std::uint64_t next_generation_ = 1;
  std::thread thread_;
};

}  // namespace mojo::app
