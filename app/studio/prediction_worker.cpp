#include "app/studio/prediction_worker.h"

#include <chrono>
#include <exception>

namespace mojo::app {

PredictionWorker::PredictionWorker() : thread_([this] { loop(); }) {}

PredictionWorker::~PredictionWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
    if (running_cancel_) running_cancel_->store(true);
  }
  wake_.notify_all();
  thread_.join();
}

std::uint64_t PredictionWorker::post(JobKind kind, std::function<void(Job&)> run) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::uint64_t g = next_generation_++;
  // A newer job of a kind replaces a queued one and cancels a running one; loading a model or a
  // clip also makes queued and running predictions stale.
  for (auto it = queue_.begin(); it != queue_.end();) {
    const bool stale =
        it->kind == kind || (kind != JobKind::kPredict && it->kind == JobKind::kPredict);
    it = stale ? queue_.erase(it) : it + 1;
  }
  if (running_ && running_cancel_ &&
      (running_kind_ == kind || (kind != JobKind::kPredict && running_kind_ == JobKind::kPredict)))
    running_cancel_->store(true);
  queue_.push_back({kind, g, std::move(run), std::make_shared<std::atomic<bool>>(false)});
  wake_.notify_all();
  return g;
}

void PredictionWorker::cancel(JobKind kind) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = queue_.begin(); it != queue_.end();)
    it = it->kind == kind ? queue_.erase(it) : it + 1;
  if (running_ && running_kind_ == kind && running_cancel_) running_cancel_->store(true);
}

void PredictionWorker::publish(WorkerEvent e) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Keep the mailbox small: a progress event supersedes the earlier ones of its job (the newest
  // partial result holds every frame of the older ones); final events are never dropped.
  if (!e.done) {
    for (auto it = events_.begin(); it != events_.end();) {
      const bool older = !it->done && it->generation == e.generation;
      if (older && !e.prediction && it->prediction) e.prediction = it->prediction;
      it = older ? events_.erase(it) : it + 1;
    }
  }
  events_.push_back(std::move(e));
}

std::deque<WorkerEvent> PredictionWorker::poll() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::deque<WorkerEvent> out;
  out.swap(events_);
  return out;
}

bool PredictionWorker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || !queue_.empty();
}

void PredictionWorker::loop() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      running_ = true;
      running_kind_ = job.kind;
      running_cancel_ = job.cancel;
    }
    const auto t0 = std::chrono::steady_clock::now();
    try {
      job.run(job);
    } catch (const std::exception& e) {  // LibTorch or Ceres: converted at the job edge
      WorkerEvent ev;
      ev.kind = job.kind, ev.generation = job.generation, ev.done = true;
      ev.error = std::string("internal error: ") + e.what();
      publish(std::move(ev));
    }
    (void)t0;
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
    running_cancel_.reset();
  }
}

namespace {
double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

std::uint64_t PredictionWorker::loadModel(const StudioModelPaths& paths) {
  return post(JobKind::kLoadModel, [this, paths](Job& job) {
    const auto t0 = std::chrono::steady_clock::now();
    WorkerEvent ev;
    ev.kind = job.kind, ev.generation = job.generation, ev.done = true;
    auto m = StudioModel::load(paths);
    if (m.ok())
      ev.model = *m;
    else
      ev.error = m.error().message();
    ev.seconds = secondsSince(t0);
    publish(std::move(ev));
  });
}

std::uint64_t PredictionWorker::loadClip(std::shared_ptr<const StudioModel> model,
                                         const std::string& path,
                                         const engine::PrepareOptions& reading) {
  return post(JobKind::kLoadClip, [this, model, path, reading](Job& job) {
    engine::PrepareOptions po = reading;
    const auto t0 = std::chrono::steady_clock::now();
    WorkerEvent ev;
    ev.kind = job.kind, ev.generation = job.generation, ev.done = true;
    auto d = ClipDocument::load(
        path, *model, po,
        [&](const engine::PrepareProgress& p) {
          WorkerEvent pe;
          pe.kind = job.kind, pe.generation = job.generation, pe.step = p.done, pe.steps = p.total;
          publish(std::move(pe));
        },
        job.cancel.get());
    if (d.ok())
      ev.document = *d;
    else
      ev.error = d.error().message();
    ev.seconds = secondsSince(t0);
    publish(std::move(ev));
  });
}

std::uint64_t PredictionWorker::predict(std::shared_ptr<const StudioModel> model,
                                        std::vector<float> history,
                                        const model::PredictOptions& options,
                                        std::optional<model::ObservedBodies> observed) {
  return post(JobKind::kPredict, [this, model, history = std::move(history), options,
                                  observed = std::move(observed)](Job& job) {
    const auto t0 = std::chrono::steady_clock::now();
    WorkerEvent ev;
    ev.kind = job.kind, ev.generation = job.generation, ev.done = true;
    auto r = model->predictor->predict(
        history, options,
        [&](int step, int steps) {
          WorkerEvent pe;
          pe.kind = job.kind, pe.generation = job.generation, pe.step = step, pe.steps = steps;
          publish(std::move(pe));
        },
        job.cancel.get(),
        [&](std::shared_ptr<const model::PredictionResult> partial) {
          WorkerEvent pe;
          pe.kind = job.kind, pe.generation = job.generation;
          pe.step = partial->frames_ready, pe.steps = partial->frames;
          pe.prediction = std::move(partial);
          publish(std::move(pe));
        },
        observed ? &*observed : nullptr);
    if (r.ok())
      ev.prediction = *r;
    else
      ev.error = r.error().message();
    ev.seconds = secondsSince(t0);
    publish(std::move(ev));
  });
}

}  // namespace mojo::app
