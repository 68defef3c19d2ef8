// TaskPool: a fixed set of worker threads that runs batches of independent
// tasks, for RunTeam to step the agents of one simulated tick side by side
// (they are separate computers in reality). The caller owns the pool and
// passes it in; nothing here is global.
//
// Thread-safety: ParallelFor may be called from one thread at a time (it
// is not reentrant: a task must not call ParallelFor on the same pool).
// Tasks of one batch run concurrently and must not touch shared state
// without their own synchronisation.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cmap::consensus {

class TaskPool {
 public:
  // `num_threads` threads in all run the tasks: the caller of ParallelFor
  // and num_threads - 1 workers. Values below 1 count as 1 (no workers).
  explicit TaskPool(int num_threads);
  ~TaskPool();
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  // Calls task(i) for every i in [0, n), each exactly once, in no particular
  // order or thread, and returns when all have returned. Tasks must not throw.
  void ParallelFor(int n, const std::function<void(int)>& task);

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

 private:
  void WorkerLoop();
  // Runs tasks of the current batch until none is left to claim.
  void Drain(std::unique_lock<std::mutex>* lock);

  std::mutex mutex_;  // guards everything below
  std::condition_variable batch_ready_;
  std::condition_variable batch_done_;
  const std::function<void(int)>* task_ = nullptr;
  int next_ = 0;     // next index to claim in the current batch
  int size_ = 0;     // indices in the current batch
  int running_ = 0;  // claimed and not yet returned
  std::uint64_t generation_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace cmap::consensus
