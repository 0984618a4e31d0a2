// N DDPG members trained together: acting, the aggregated policy and the update of all members.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bamddpg/central_replay.h"
#include "bamddpg/ddpg_member.h"
#include "bamddpg/thread_pool.h"

namespace bamddpg {

struct EnsembleConfig {
  int members = 3;
  DdpgConfig member;
  // Threads for updating the members in parallel; 0 = one per core, at most one per member.
  int threads = 0;
  uint64_t seed = 1;
  // Throws std::invalid_argument naming the field (members = 0, a bad member setting...).
  void validate() const;
};

// Derives independent, reproducible seeds for the parts of a run from one seed (splitmix64).
uint64_t deriveSeed(uint64_t seed, uint64_t stream);

class Ensemble {
 public:
  explicit Ensemble(const EnsembleConfig& config);

  const EnsembleConfig& config() const { return config_; }
  int size() const { return static_cast<int>(members_.size()); }
  int stateSize() const { return config_.member.state_size; }
  int actionSize() const { return config_.member.action_size; }
  DdpgMember& member(int i) { return *members_[static_cast<size_t>(i)]; }
  const DdpgMember& member(int i) const { return *members_[static_cast<size_t>(i)]; }

  // Subpolicy i: mu_i(s).
  void act(int member, const Scalar* state, Scalar* action);
  // The final policy mu(s) = mean of mu_i(s), and optionally the members' spread (population
  // standard deviation per action dimension).
  void aggregateAct(const Scalar* state, Scalar* mean, Scalar* spread = nullptr);
  // Every member's action from the last aggregateAct(), one column per member.
  const Matrix& memberActions() const { return member_actions_; }

  // Updates every member once from the shared replay (Algorithm 1, inner loop over i), members in
  // parallel. Each member draws from its own generator, so the result does not depend on the
  // number of threads. Returns each member's statistics.
  const std::vector<UpdateStats>& updateAll(const CentralReplay& replay);

 private:
  EnsembleConfig config_;
  std::vector<std::unique_ptr<DdpgMember>> members_;
  std::vector<UpdateStats> stats_;
  Matrix member_actions_;  // action x members, for aggregation
  ThreadPool pool_;
};

}  // namespace bamddpg
