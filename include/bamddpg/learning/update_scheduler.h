// Runs the members' updates on worker threads without a barrier per environment step.
//
// Each member owns a short queue of staged minibatches. The caller stages member i's next batch
// (drawn from the replay buffer on the caller's thread, so the draw does not depend on timing) and
// submits it; a worker takes, among the members that have a batch queued and are not already being
// updated, the one submitted longest ago, so one member's updates stay in order while different
// members overlap freely, also across steps, and the caller decides who goes first. With 5
// members on 2 threads no thread waits at the end of a step for the one that got 3 members, and
// the environment can step while the updates of the members not acting run.
// Waiting for a member (before it acts or is read) makes the results identical to running every
// update at once, in order, whatever the number of threads.
#pragma once

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace bamddpg {

class UpdateScheduler {
 public:
  // The workers run this much nicer than the thread that made them (docs/experiments/speed.md, "Learning
  // throughput": on TORCS with two cores, no slower, and updates running 92 % of the time instead
  // of 85 %). Results do not depend on it.
  static constexpr int kWorkerNice = 10;
  static int workerNice(int creator_nice) { return std::min(creator_nice + kWorkerNice, 19); }

  // `learn(member, slot, worker)` runs one staged update on worker thread `worker`; `depth`
  // batches per member may wait in line.
  UpdateScheduler(int workers, int members, int depth, std::function<void(int, int, int)> learn);
  ~UpdateScheduler();
  UpdateScheduler(const UpdateScheduler&) = delete;
  UpdateScheduler& operator=(const UpdateScheduler&) = delete;

  // Blocks until `member` has a free staging slot and returns it; stage into it, then submit().
  int acquireSlot(int member);
  void submit(int member);
  // Blocks until `member` has no update queued or running; rethrows an update's exception.
  void waitMember(int member);
  void waitAll();
  int workers() const { return static_cast<int>(threads_.size()); }
  // Wall time the workers have spent in updates, summed over workers (finished updates).
  double busySeconds();
  // Wall time during which at least one worker was in an update.
  double learningSeconds();

 private:
  struct Queue {
    int head = 0;    // slot of the oldest queued batch
    int queued = 0;  // batches waiting or running
    bool running = false;
    std::vector<long> tickets;  // submission number of the batch in each slot
    std::exception_ptr error;
  };
  void workerLoop(int worker);
  void rethrow(Queue& q);

  std::function<void(int, int, int)> learn_;
  int depth_;
  std::vector<Queue> queues_;
  long next_ticket_ = 0;
  bool stopping_ = false;
  double busy_seconds_ = 0.0;
  int running_ = 0;                                       // updates in progress
  std::chrono::steady_clock::time_point learning_since_;  // when running_ last rose from 0
  double learning_seconds_ = 0.0;
  std::mutex mutex_;
  std::condition_variable work_, progress_;
  std::vector<std::thread> threads_;
};

}  // namespace bamddpg
