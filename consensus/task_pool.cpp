#include "consensus/task_pool.h"

namespace cmap::consensus {

TaskPool::TaskPool(int num_threads) {
  for (int i = 1; i < num_threads; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

TaskPool::~TaskPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  batch_ready_.notify_all();
  for (auto& w : workers_) w.join();
}

void TaskPool::Drain(std::unique_lock<std::mutex>* lock) {
  while (next_ < size_) {
    const int i = next_++;
    ++running_;
    const auto* task = task_;
    lock->unlock();
    (*task)(i);
    lock->lock();
    --running_;
  }
  if (running_ == 0) batch_done_.notify_all();
}

void TaskPool::WorkerLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  std::uint64_t seen = generation_;
  while (true) {
    batch_ready_.wait(lock, [&] { return stopping_ || generation_ != seen; });
    if (stopping_) return;
    seen = generation_;
    Drain(&lock);
  }
}

void TaskPool::ParallelFor(int n, const std::function<void(int)>& task) {
  if (n <= 0) return;
  if (workers_.empty() || n == 1) {
    for (int i = 0; i < n; ++i) task(i);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  task_ = &task;
  next_ = 0;
  size_ = n;
  running_ = 0;
  ++generation_;
  batch_ready_.notify_all();
  Drain(&lock);
  batch_done_.wait(lock, [&] { return next_ >= size_ && running_ == 0; });
  task_ = nullptr;
  size_ = 0;
  next_ = 0;
}

}  // namespace cmap::consensus
