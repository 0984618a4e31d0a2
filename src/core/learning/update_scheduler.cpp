#include "bamddpg/learning/update_scheduler.h"

#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>

namespace bamddpg {

UpdateScheduler::UpdateScheduler(int workers, int members, int depth, std::function<void(int, int, int)> learn)
    : learn_(std::move(learn)), depth_(depth), queues_(static_cast<size_t>(members)) {
  if (workers < 1) throw std::invalid_argument("update scheduler: " + std::to_string(workers) + " workers is below 1");
  if (depth < 1) throw std::invalid_argument("update scheduler: queue depth must be at least 1");
  for (Queue& q : queues_) q.tickets.assign(static_cast<size_t>(depth), 0);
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
    Queue& q = queues_[static_cast<size_t>(member)];
    q.tickets[static_cast<size_t>((q.head + q.queued) % depth_)] = next_ticket_++;
    ++q.queued;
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

double UpdateScheduler::learningSeconds() {
  std::lock_guard<std::mutex> lock(mutex_);
  double seconds = learning_seconds_;
  if (running_ > 0)
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - learning_since_).count();
  return seconds;
}

void UpdateScheduler::workerLoop(int worker) {
  // Named for top -H and perf: which thread of a training process does what.
  pthread_setname_np(pthread_self(), ("bamddpg_update" + std::to_string(worker)).c_str());
  // Below the threads the training waits on (the loop, the environments, a simulator such as
  // torcs-bin): a core they want is theirs at once, and the updates take what is left of the
  // step, which they have until the member acts again. With the cores shared, the updates then
  // run through the step instead of in a burst at its start that leaves the cores to the
  // simulator alone after it. A higher nice value needs no privilege; Linux sets it per thread.
  const id_t self = static_cast<id_t>(::gettid());
  ::setpriority(PRIO_PROCESS, self, workerNice(::getpriority(PRIO_PROCESS, self)));
  const int members = static_cast<int>(queues_.size());
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    int chosen = -1;
    work_.wait(lock, [&] {
      if (stopping_) return true;
      long oldest = 0;
      for (int i = 0; i < members; ++i) {
        const Queue& q = queues_[static_cast<size_t>(i)];
        const long ticket = q.tickets[static_cast<size_t>(q.head)];
        if (q.queued > 0 && !q.running && (chosen < 0 || ticket < oldest)) {
          chosen = i;
          oldest = ticket;
        }
      }
      return chosen >= 0;
    });
    if (chosen < 0) return;  // stopping
    Queue& q = queues_[static_cast<size_t>(chosen)];
    q.running = true;
    const int slot = q.head;
    const auto started = std::chrono::steady_clock::now();
    if (running_++ == 0) learning_since_ = started;
    lock.unlock();
    std::exception_ptr error;
    try {
      learn_(chosen, slot, worker);
    } catch (...) {
      error = std::current_exception();
    }
    const auto finished = std::chrono::steady_clock::now();
    lock.lock();
    busy_seconds_ += std::chrono::duration<double>(finished - started).count();
    if (--running_ == 0) learning_seconds_ += std::chrono::duration<double>(finished - learning_since_).count();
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
