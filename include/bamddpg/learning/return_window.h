// One episode's last steps folded into n-step transitions for the replay (n_step): the step
// (s_t, a_t) with R = r_t + gamma r_t+1 + ... + gamma^(k-1) r_t+k-1 and s_t+k, where k = n, or
// fewer for the steps that the episode's end leaves short. The critic then bootstraps from s_t+k
// with gamma^k, so a reward reaches the value of the state n steps before it in one update, not
// only after n rounds of updates have carried it back one step at a time.
#pragma once

#include <vector>

#include "bamddpg/learning/replay_buffer.h"
#include "bamddpg/util/types.h"

namespace bamddpg {

class ReturnWindow {
 public:
  // Throws std::invalid_argument when steps is below 1 or gamma outside [0, 1].
  ReturnWindow(int steps, double gamma, int state_size, int action_size);

  // Forgets the pending steps (a new episode).
  void clear();
  // Whether the next add() makes the oldest pending step's n-step transition whole.
  bool completesWithNextStep() const { return pending_ == steps_ - 1; }
  bool full() const { return pending_ == steps_; }
  int pending() const { return pending_; }

  // Adds (s_t, a_t, r_t); the window must not be full.
  void add(const Scalar* state, const Scalar* action, double reward);
  // The oldest pending step's transition to `next_state` over every pending step's reward, which
  // then leaves the window. `terminal`: the last of those rewards ended the episode for good. The
  // view points into the window and `next_state`: it stays valid until the next add().
  TransitionView takeOldest(const Scalar* next_state, bool terminal);

 private:
  int steps_;
  double gamma_;
  Matrix states_, actions_;  // a column per pending step, a ring starting at oldest_
  std::vector<double> rewards_;
  int oldest_ = 0;
  int pending_ = 0;
};

}  // namespace bamddpg
