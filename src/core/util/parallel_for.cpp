#include "bamddpg/util/parallel_for.h"

#include <stdexcept>
#include <string>

namespace bamddpg {

ParallelFor::ParallelFor(int helpers) {
  if (helpers < 0) throw std::invalid_argument("parallel for: " + std::to_string(helpers) + " helpers is negative");
  for (int i = 0; i < helpers; ++i) threads_.emplace_back([this] { helperLoop(); });
}

ParallelFor::~ParallelFor() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void ParallelFor::take(const std::function<void(int)>& body, int n) {
  for (int i = next_.fetch_add(1, std::memory_order_relaxed); i < n;
       i = next_.fetch_add(1, std::memory_order_relaxed)) {
    try {
      body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
  }
}

void ParallelFor::run(int n, const std::function<void(int)>& body) {
  if (n <= 0) return;
  if (threads_.empty() || n == 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    n_ = n;
    next_.store(0, std::memory_order_relaxed);
    open_ = true;
    ++generation_;
  }
  wake_.notify_all();
  take(body, n);
  {
    // From here no helper joins; the ones inside finish the index they hold.
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = false;
  }
  while (inside_.load(std::memory_order_acquire) != 0) std::this_thread::yield();
  std::exception_ptr error;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::swap(error, error_);
  }
  if (error) std::rethrow_exception(error);
}

void ParallelFor::helperLoop() {
  long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || (open_ && generation_ != seen); });
    if (stopping_) return;
    seen = generation_;
    // Counted under the lock, so run() sees every helper that joined before it closed the run.
    inside_.fetch_add(1, std::memory_order_relaxed);
    const std::function<void(int)>* body = body_;
    const int n = n_;
    lock.unlock();
    take(*body, n);
    inside_.fetch_sub(1, std::memory_order_release);
    lock.lock();
  }
}

}  // namespace bamddpg
