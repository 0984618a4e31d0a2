// Where a training run's wall time goes, as the training loop's thread sees it: seconds summed per
// part. The parts follow one another on that thread, so with the time nothing accounts for they
// add up to the wall time; the update workers run beside them (their busy time is the ensemble's).
#pragma once

#include <chrono>
#include <string>

namespace bamddpg {

struct TrainingProfile {
  double race_starts_s = 0.0;        // Environment::reset: a new episode (for TORCS a race start)
  double environment_steps_s = 0.0;  // Environment::step: the simulator's compute and the exchange with it
  double update_wait_s = 0.0;        // waiting for the acting member's updates before it acts
  double acting_s = 0.0;             // actor inference and exploration noise
  double storing_s = 0.0;            // transitions into the replay buffer
  double staging_s = 0.0;            // drawing the members' minibatches, waiting for a staging slot
  double episode_ends_s = 0.0;       // the per-episode callback (learning curve, progress line)
  double validation_s = 0.0;         // validations after each chunk (TORCS: lap checks)
  double checkpoints_s = 0.0;        // checkpoints and actor files
  long steps = 0;                    // environment steps, over all environments
  long updates_ahead = 0;            // member updates submitted while their round's races stepped
  long updates_after_stores = 0;     // and those whose minibatch drew a transition of their round

  double accountedSeconds() const;
};

// Adds the seconds since the timer's start (or its last lap) to a part.
class PartTimer {
 public:
  PartTimer() : last_(std::chrono::steady_clock::now()) {}
  void lap(double& part) {
    const auto now = std::chrono::steady_clock::now();
    part += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_;
};

// What the update workers did meanwhile (Ensemble::learningSeconds and updateSeconds).
struct WorkerTimes {
  double learning_s = 0.0;  // wall time with at least one update running
  double busy_s = 0.0;      // summed over the workers
  int workers = 1;
};

// `key: value` lines: steps, wall time, steps per second, each part's share of the wall time
// (share_other: what no part accounts for), the time outside updates, the workers' busy share and
// the share of the updates that ran beside their round's steps.
std::string profileKeyValues(const TrainingProfile& profile, double wall_s, const WorkerTimes& workers);

}  // namespace bamddpg
