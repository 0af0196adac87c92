// A small fixed-size thread pool for the engines' data-parallel loops.
//
// Work is cut into chunks whose boundaries depend only on the problem size
// and the grain, never on the thread count; each element is computed by the
// same code whichever thread runs it, so results are identical for any
// number of threads. (OpenMP would do the same, but exceptions thrown inside
// an observation must reach the caller, which a std::thread pool makes easy.)
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace vitruvian::optim {

class ThreadPool {
 public:
  /// threads == 0: one per hardware thread; threads == 1: everything runs on
  /// the calling thread.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Number of threads that work on a loop, the caller included.
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls body(begin, end) for consecutive chunks of [0, n) of `grain`
  /// elements (the last may be shorter), concurrently. Rethrows the first
  /// exception a chunk threw, after all chunks have finished.
  void parallel_for(std::size_t n, std::size_t grain,
                    const std::function<void(std::size_t, std::size_t)>& body);

 private:
  struct Job;
  void worker_loop();
  void run_chunks(Job& job);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::shared_ptr<Job> job_;
  std::uint64_t generation_ = 0;
  bool stopping_ = false;
};

/// Resolves a `threads` option: 0 means every hardware thread.
int resolve_threads(int threads);

}  // namespace vitruvian::optim
