// A loop over [0, n) shared by the calling thread and a few helper threads, for short parallel
// work such as the aggregated action (each member's action costs ~10 us, the whole call ~100 us).
//
// The indices come from one shared counter and the caller starts taking them at once, so it never
// waits for a helper to wake up: a helper that wakes late just takes fewer indices (none, if the
// caller is done first). A call is then never much slower than the plain loop, and it is up to
// (1 + helpers) times faster when the helpers are awake. What each index writes is up to the body;
// writing results into per-index slots and combining them afterwards in index order keeps results
// identical whatever the number of threads.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace bamddpg {

class ParallelFor {
 public:
  explicit ParallelFor(int helpers);
  ~ParallelFor();
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;

  // Runs body(i) for every i in [0, n) once, returning when all have finished. Rethrows the first
  // exception a body threw (the other indices still run). Not reentrant: one run at a time.
  void run(int n, const std::function<void(int)>& body);
  int helpers() const { return static_cast<int>(threads_.size()); }

 private:
  void helperLoop();
  void take(const std::function<void(int)>& body, int n);

  std::mutex mutex_;
  std::condition_variable wake_;
  long generation_ = 0;  // one per run(), so a helper joins each run at most once
  bool open_ = false;    // helpers may join the current run
  bool stopping_ = false;
  const std::function<void(int)>* body_ = nullptr;
  int n_ = 0;
  std::exception_ptr error_;
  std::atomic<int> next_{0};    // the next index to take
  std::atomic<int> inside_{0};  // helpers inside the current run
  std::vector<std::thread> threads_;
};

}  // namespace bamddpg
