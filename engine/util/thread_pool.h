// A fixed set of worker threads for data-parallel loops: parallelFor(n, fn) runs fn(i) for
// i in [0, n) on the workers and the calling thread, and returns when all are done. Indices are
// handed out one at a time (good for uneven work such as clips of different lengths). A pool with
// one thread runs everything on the caller. Exceptions thrown by fn are caught on the worker and
// the first one is rethrown on the caller (none cross a thread boundary unhandled).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mojo::engine {

class ThreadPool {
 public:
  // threads <= 0: std::thread::hardware_concurrency(). Counts the calling thread.
  // nice_increment (0..19, Linux): added to the pool's own threads' nice value (the calling
  // thread keeps its priority), so that work spread over the pool yields the other cores to
  // interactive threads (the Studio's viewport) while it still uses them when they are idle.
  explicit ThreadPool(int threads = 0, int nice_increment = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int numThreads() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs fn(i) for every i in [0, n). Not reentrant: one loop at a time per pool.
  void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn);

  static int defaultThreads();

 private:
  void workerLoop();
  void runItems();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t)>* fn_ = nullptr;
  std::size_t n_ = 0;
  std::atomic<std::size_t> next_{0};
  int active_ = 0;  // workers inside the current loop
  unsigned long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace mojo::engine
