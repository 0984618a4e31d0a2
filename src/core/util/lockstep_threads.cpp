#include "bamddpg/util/lockstep_threads.h"

#include <pthread.h>

#include <stdexcept>
#include <string>

namespace bamddpg {

LockstepThreads::LockstepThreads(int n) {
  if (n < 1) throw std::invalid_argument("lockstep threads: " + std::to_string(n) + " indices (need at least 1)");
  errors_.resize(static_cast<size_t>(n));
  for (int k = 1; k < n; ++k) threads_.emplace_back([this, k] { threadLoop(k); });
}

LockstepThreads::~LockstepThreads() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void LockstepThreads::run(const std::function<void(int)>& body) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    running_ = static_cast<int>(threads_.size());
    for (std::exception_ptr& e : errors_) e = nullptr;
    ++generation_;
  }
  start_.notify_all();
  try {
    body(0);
  } catch (...) {
    errors_[0] = std::current_exception();  // only this thread writes index 0
  }
  std::unique_lock<std::mutex> lock(mutex_);
  finished_.wait(lock, [&] { return running_ == 0; });
  body_ = nullptr;
  for (const std::exception_ptr& e : errors_) {
    if (e) std::rethrow_exception(e);
  }
}

void LockstepThreads::threadLoop(int index) {
  pthread_setname_np(pthread_self(), ("bamddpg_env" + std::to_string(index)).c_str());
  long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
    if (stopping_) return;
    seen = generation_;
    const std::function<void(int)>* body = body_;
    lock.unlock();
    std::exception_ptr error;
    try {
      (*body)(index);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    errors_[static_cast<size_t>(index)] = error;
    if (--running_ == 0) finished_.notify_one();
  }
}

}  // namespace bamddpg
