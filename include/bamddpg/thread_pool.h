// A fixed set of worker threads that run the iterations of a loop in parallel.
//
// The ensemble calls parallelFor once per environment step, so the workers are created once and
// woken per call rather than spawned; the calling thread works too. Task i runs on whichever
// thread takes it first, so a task must not depend on which thread runs it.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace bamddpg {

class ThreadPool {
 public:
  // `threads` counts the calling thread: 1 means no worker at all.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Runs task(i) for every i in [0, count) and returns when all have finished; rethrows the first
  // exception a task threw (the other tasks still run to completion).
  template <typename Task>
  void parallelFor(int count, Task&& task) {
    run(count, [](void* context, int i) { (*static_cast<Task*>(context))(i); }, &task);
  }

 private:
  using Trampoline = void (*)(void*, int);
  void run(int count, Trampoline trampoline, void* context);
  void workerLoop();
  void drain();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable finished_;
  long generation_ = 0;
  bool stopping_ = false;
  int busy_workers_ = 0;

  // The job under way.
  Trampoline trampoline_ = nullptr;
  void* context_ = nullptr;
  int count_ = 0;
  std::atomic<int> next_{0};
  std::exception_ptr error_;
  std::mutex error_mutex_;
};

}  // namespace bamddpg
