// N DDPG members trained together: acting, the aggregated policy and the update of all members.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bamddpg/learning/central_replay.h"
#include "bamddpg/learning/ddpg_member.h"
#include "bamddpg/learning/update_scheduler.h"
#include "bamddpg/util/parallel_for.h"

namespace bamddpg {

struct EnsembleConfig {
  int members = 3;
  DdpgConfig member;
  // Worker threads that update the members; 0 = one per core, at most one per member.
  int threads = 0;
  // Threads that compute the members' actions of one aggregated action, the caller included.
  // 0 = automatic: one per core (at most one per member) when the actors' weights together
  // exceed kSharedActBytes, else the caller alone. Results do not depend on it.
  int act_threads = 0;
  uint64_t seed = 1;
  // Throws std::invalid_argument naming the field (members = 0, a bad member setting...).
  void validate() const;
};

// Above this many bytes of actor weights an aggregated action is bound by the bandwidth from L3
// or DRAM to one core (the weights outgrow its L2), and a second core adds bandwidth. Below it a
// helper costs more (its wake-up, members' weights moving between cores' caches) than it saves:
// measured here, 3 actors of 29-128-128-3 took 2.2 us alone and 4.2 us shared with a helper,
// 10 of 29-300-600-3 88 us alone and 73 us shared (p50).
constexpr size_t kSharedActBytes = size_t{4} << 20;

// Derives independent, reproducible seeds for the parts of a run from one seed (splitmix64).
uint64_t deriveSeed(uint64_t seed, uint64_t stream);
// The seed of a run's replay (its bootstrap subsamples) from the run's seed: one definition, so
// that the tools, the trainer node and the tests build the same run from the same seed.
inline uint64_t replaySeed(uint64_t run_seed) { return deriveSeed(run_seed, 77); }

class Ensemble {
 public:
  explicit Ensemble(const EnsembleConfig& config);

  const EnsembleConfig& config() const { return config_; }
  int size() const { return static_cast<int>(members_.size()); }
  int stateSize() const { return config_.member.state_size; }
  int actionSize() const { return config_.member.action_size; }
  // A member, once every update submitted for it has finished (so its weights can be read).
  DdpgMember& member(int i);
  const DdpgMember& member(int i) const;

  // Blocks until member i's submitted updates have finished (act() does so itself).
  void waitForMember(int i) const;
  // Subpolicy i: member i's policy (its averaged actor when kept, else mu_i(s)), after its
  // submitted updates.
  void act(int member, const Scalar* state, Scalar* action);
  // Member i's online actor mu_i(s), the one that explores in training.
  void actOnline(int member, const Scalar* state, Scalar* action);
  // The final policy mu(s) = mean of mu_i(s), and optionally the members' spread (population
  // standard deviation per action dimension). The members act on `act_threads` threads; the
  // helper threads start with the first call.
  void aggregateAct(const Scalar* state, Scalar* mean, Scalar* spread = nullptr);
  // Every member's action from the last aggregateAct(), one column per member.
  const Matrix& memberActions() const { return member_actions_; }

  // Submits one update of every member from the shared replay (Algorithm 1, inner loop over i)
  // and returns without waiting: the minibatches are drawn now, on this thread, and the updates
  // run on the workers while the caller goes on (the replay buffer may change meanwhile). Results
  // are identical to updating every member at once, in order, whatever the number of threads.
  // An update's error (a diverged loss) is rethrown by the next call that waits for that member.
  // Workers take the updates in the order submitted: `first` goes first (then first + 1, ...
  // wrapping around), so the member that will be waited for soonest is updated soonest.
  void updateAll(const CentralReplay& replay, int first = 0);
  // Member i's part of updateAll(): stages its next update and submits it.
  void update(int member, const CentralReplay& replay);
  // update() while the replay's announced transitions are not stored yet: when member i's
  // minibatch avoids their slots it is the one update() would draw after the stores, and the
  // update is submitted now (true); otherwise nothing changes (false) and update() comes later.
  // Safe from several threads at once for different members while the replay does not change.
  bool updateAhead(int member, const CentralReplay& replay);
  // Waits for every submitted update; rethrows the first error.
  void synchronize() const;
  // Each member's statistics of its latest finished update (waits for the submitted ones).
  const std::vector<UpdateStats>& stats() const;
  // The members' update statistics summed since the last call (waits for the submitted updates):
  // a learning curve's per-episode critic loss, Q and actor objective.
  UpdateTotals takeUpdateTotals();
  int threads() const { return scheduler_->workers(); }
  // Threads that compute an aggregated action's members (EnsembleConfig::act_threads resolved).
  int actThreads() const;
  // Seconds the worker threads have spent updating members, summed over the threads.
  double updateSeconds() const { return scheduler_->busySeconds(); }
  // Wall seconds during which at least one update was running.
  double learningSeconds() const { return scheduler_->learningSeconds(); }

 private:
  void checkMember(int member) const;

  EnsembleConfig config_;
  std::vector<std::unique_ptr<DdpgMember>> members_;
  std::vector<UpdateStats> stats_;
  std::vector<UpdateTotals> totals_;               // per member, written by the worker updating it
  std::vector<DdpgMember::LearnScratch> scratch_;  // one per worker thread
  Matrix member_actions_;                          // action x members, for aggregation
  std::unique_ptr<ParallelFor> act_team_;
  std::unique_ptr<UpdateScheduler> scheduler_;  // last: its workers use the members
};

}  // namespace bamddpg
