// Runs body(k) for k in [0, n) at once, each index on a thread of its own (index 0 on the caller's),
// and returns when all have finished. For bodies that mostly wait for another process, such as an
// environment step waiting for its simulator's answer: the simulators then compute side by side.
//
// Unlike ParallelFor (many short bodies shared from one counter, the caller spinning at the end),
// each index always runs on the same thread and the caller sleeps while it waits, so a wait of a
// millisecond costs no CPU that the simulators or the update workers could use.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace bamddpg {

class LockstepThreads {
 public:
  // n - 1 threads; body(0) runs on the caller's.
  explicit LockstepThreads(int n);
  ~LockstepThreads();
  LockstepThreads(const LockstepThreads&) = delete;
  LockstepThreads& operator=(const LockstepThreads&) = delete;

  int size() const { return static_cast<int>(threads_.size()) + 1; }
  // Runs body(k) once for every k in [0, size()). Once all have finished, rethrows the exception of
  // the lowest index that threw, so which error the caller sees does not depend on timing.
  // Not reentrant: one run at a time.
  void run(const std::function<void(int)>& body);

 private:
  void threadLoop(int index);

  std::mutex mutex_;
  std::condition_variable start_, finished_;
  long generation_ = 0;  // one per run()
  int running_ = 0;      // thread indices of the current run not yet finished
  bool stopping_ = false;
  const std::function<void(int)>* body_ = nullptr;
  std::vector<std::exception_ptr> errors_;  // per index, of the current run
  std::vector<std::thread> threads_;
};

}  // namespace bamddpg
