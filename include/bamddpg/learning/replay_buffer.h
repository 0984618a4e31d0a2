// The centralized experience replay buffer that every member fills and samples (Algorithm 1, R).
//
// A ring of fixed-size records [s | a | r | s' | end] in one flat float array: inserting is
// one copy into the next slot, and gathering a minibatch reads one contiguous record per sample.
// `end` is the transition's step count k (s' is s_t+k, r the discounted sum of k rewards; 1 but
// with n_step), negated when the last of those steps ended the episode for good (terminal).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "bamddpg/util/types.h"

namespace bamddpg {

struct TransitionView {
  const Scalar* state;
  const Scalar* action;
  Scalar reward;
  const Scalar* next_state;
  bool terminal;  // a true end (success, crash), not a time limit: the target then has no bootstrap term
  int steps = 1;  // the environment steps from state to next_state, whose rewards `reward` sums
};

class ReplayBuffer {
 public:
  // Throws std::invalid_argument when capacity, state or action size is below 1.
  ReplayBuffer(Index capacity, int state_size, int action_size);

  // Stores a transition in the next slot, overwriting the oldest once full; returns the slot.
  // Throws std::invalid_argument (and stores nothing) when any value is not finite.
  Index add(const TransitionView& transition);
  // Whether add() would store it: every value finite, at least one step.
  bool accepts(const TransitionView& transition) const;

  Index capacity() const { return capacity_; }
  Index size() const { return size_; }
  bool full() const { return size_ == capacity_; }
  // Slot the next add() writes.
  Index nextSlot() const { return next_; }
  int stateSize() const { return state_size_; }
  int actionSize() const { return action_size_; }
  Index recordSize() const { return record_size_; }

  const Scalar* state(Index slot) const { return record(slot); }
  const Scalar* action(Index slot) const { return record(slot) + state_size_; }
  Scalar reward(Index slot) const { return record(slot)[state_size_ + action_size_]; }
  const Scalar* nextState(Index slot) const { return record(slot) + state_size_ + action_size_ + 1; }
  bool terminal(Index slot) const { return endIsTerminal(record(slot)[record_size_ - 1]); }
  int steps(Index slot) const { return static_cast<int>(endSteps(record(slot)[record_size_ - 1])); }

  // A record's last value, `end`: its step count, negated when terminal. The one rule for every
  // reader of raw records (a member's staged minibatch, a checkpoint's replay).
  static Scalar endOf(int steps, bool terminal) { return static_cast<Scalar>(terminal ? -steps : steps); }
  static bool endIsTerminal(Scalar end) { return end < Scalar(0); }
  static Scalar endSteps(Scalar end) { return std::abs(end); }

  // For checkpoints: the raw records and the ring position.
  const std::vector<Scalar>& records() const { return data_; }
  // Replaces the contents; throws std::invalid_argument when sizes do not fit this buffer.
  void restore(std::vector<Scalar> records, Index size, Index next_slot);

 private:
  const Scalar* record(Index slot) const { return data_.data() + slot * record_size_; }

  Index capacity_;
  int state_size_;
  int action_size_;
  Index record_size_;
  Index size_ = 0;
  Index next_ = 0;
  std::vector<Scalar> data_;
};

}  // namespace bamddpg
