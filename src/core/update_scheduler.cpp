#include "bamddpg/update_scheduler.h"

#include <chrono>
#include <stdexcept>
#include <string>

namespace bamddpg {

UpdateScheduler::UpdateScheduler(int workers, int members, int depth, std::function<void(int, int, int)> learn)
    : learn_(std::move(learn)), depth_(depth), queues_(static_cast<size_t>(members)) {
  if (workers < 1) throw std::invalid_argument("update scheduler: " + std::to_string(workers) + " workers is below 1");
  if (depth < 1) throw std::invalid_argument("update scheduler: queue depth must be at least 1");
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this, i] { workerLoop(i); });
}

UpdateScheduler::~UpdateScheduler() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    progress_.wait(lock, [this] {
      for (const Queue& q : queues_) {
        if (q.queued > 0) return false;
      }
      return true;
    });
    stopping_ = true;
  }
  work_.notify_all();
  for (std::thread& t : threads_) t.join();
}

int UpdateScheduler::acquireSlot(int member) {
  std::unique_lock<std::mutex> lock(mutex_);
  Queue& q = queues_[static_cast<size_t>(member)];
  progress_.wait(lock, [&] { return q.queued < depth_; });
  return (q.head + q.queued) % depth_;
}

void UpdateScheduler::submit(int member) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++queues_[static_cast<size_t>(member)].queued;
  }
  work_.notify_one();
}

void UpdateScheduler::rethrow(Queue& q) {
  if (q.error) {
    std::exception_ptr error = q.error;
    q.error = nullptr;
    std::rethrow_exception(error);
  }
}

void UpdateScheduler::waitMember(int member) {
  std::unique_lock<std::mutex> lock(mutex_);
  Queue& q = queues_[static_cast<size_t>(member)];
  progress_.wait(lock, [&] { return q.queued == 0; });
  rethrow(q);
}

void UpdateScheduler::waitAll() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (Queue& q : queues_) progress_.wait(lock, [&] { return q.queued == 0; });
  for (Queue& q : queues_) rethrow(q);
}

double UpdateScheduler::busySeconds() {
  std::lock_guard<std::mutex> lock(mutex_);
  return busy_seconds_;
}

void UpdateScheduler::workerLoop(int worker) {
  const int members = static_cast<int>(queues_.size());
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    int chosen = -1;
    work_.wait(lock, [&] {
      if (stopping_) return true;
      for (int k = 0; k < members; ++k) {
        const int i = (next_member_ + k) % members;
        const Queue& q = queues_[static_cast<size_t>(i)];
        if (q.queued > 0 && !q.running) {
          chosen = i;
          return true;
        }
      }
      return false;
    });
    if (chosen < 0) return;  // stopping
    next_member_ = (chosen + 1) % members;
    Queue& q = queues_[static_cast<size_t>(chosen)];
    q.running = true;
    const int slot = q.head;
    lock.unlock();
    std::exception_ptr error;
    const auto started = std::chrono::steady_clock::now();
    try {
      learn_(chosen, slot, worker);
    } catch (...) {
      error = std::current_exception();
    }
    const auto finished = std::chrono::steady_clock::now();
    lock.lock();
    busy_seconds_ += std::chrono::duration<double>(finished - started).count();
    q.running = false;
    q.head = (q.head + 1) % depth_;
    --q.queued;
    if (error && !q.error) q.error = error;
    progress_.notify_all();
    // Another batch of this member may now be taken by any worker.
    if (q.queued > 0) work_.notify_one();
  }
}

}  // namespace bamddpg
