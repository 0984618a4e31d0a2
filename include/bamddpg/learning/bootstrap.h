// m-out-of-n bootstrap over the shared replay buffer (paper section 3.3).
//
// Member i learns only from its own subsample S_i: exactly m = max(1, round(ratio * n)) of the n
// stored transitions, a uniformly random m-subset drawn without replacement, kept uniform as the
// buffer grows and wraps. Each insert updates every member's subsample in O(1) (a few swaps between
// two index lists), and a minibatch draws uniformly from S_i alone (with replacement between the
// draws of one batch, as DDPG's uniform replay does). With ratio = 1 every member sees all of R,
// which is plain DDPG sampling.
#pragma once

#include <cstdint>
#include <vector>

#include "bamddpg/util/types.h"

namespace bamddpg {

class BootstrapSampler {
 public:
  // Throws std::invalid_argument for members < 1, capacity < 1 or ratio outside (0, 1].
  BootstrapSampler(int members, Index capacity, double ratio, uint64_t seed);

  // Call after the buffer stored a transition in `slot`, with the buffer's new size; `overwrote`
  // says the slot held an older transition, which leaves every subsample it was in.
  void onInsert(Index slot, Index stored, bool overwrote);

  // Inserts that can be taken back: between beginTentative() and commit() or rollBack() every
  // change of the subsamples is logged, so that rollBack() restores them (lists in order, the
  // generator) exactly as they were at beginTentative(). Lets the replay announce a round's
  // transitions before the environments have returned them (CentralReplay::announce).
  void beginTentative();
  void commit();
  void rollBack();
  bool tentative() const { return tentative_; }

  // Subsample size for n stored transitions.
  Index subsampleSize(Index stored) const;

  // Fills `slots` with `count` slots drawn uniformly from member's subsample.
  // Requires at least one stored transition.
  void sample(int member, Rng& rng, int count, Index* slots) const;

  int members() const { return static_cast<int>(subsamples_.size()); }
  double ratio() const { return ratio_; }
  Index stored() const { return stored_; }
  const std::vector<int32_t>& subsample(int member) const { return subsamples_[member].in; }
  // The stored slots outside member's subsample.
  const std::vector<int32_t>& complement(int member) const { return subsamples_[member].out; }

  // For checkpoints: the complete state is each member's two lists, in order, and the generator.
  Rng& generator() { return rng_; }
  const Rng& generator() const { return rng_; }
  // Rebuilds from saved lists; throws std::invalid_argument (changing nothing) when they are not
  // consistent with `stored` transitions (wrong sizes, duplicates, slots out of range).
  void restore(Index stored, const std::vector<std::vector<int32_t>>& in_lists,
               const std::vector<std::vector<int32_t>>& out_lists);

 private:
  // S_i and its complement among the stored slots, with every slot's position in its list, so that
  // moving a slot from one list to the other is a constant-time swap-remove and append.
  struct Subsample {
    std::vector<int32_t> in;
    std::vector<int32_t> out;
    std::vector<int32_t> position;   // index of the slot inside `in` or `out`
    std::vector<uint8_t> member_of;  // 1: in S_i, 0: not, 2: slot not stored yet
  };

  // One change of a subsample, enough to undo it: a removal (from `membership`'s list, at
  // `position`) or an append.
  struct Change {
    int32_t member;
    int32_t slot;
    int32_t position;  // -1: an append
    uint8_t membership;
  };

  void removeSlot(Subsample& s, int32_t slot);
  void moveRandom(std::vector<int32_t>& from, Subsample& s, uint8_t to_membership);
  void append(Subsample& s, int32_t slot, uint8_t membership);
  void log(const Subsample& s, int32_t slot, int32_t position, uint8_t membership);
  void undo(const Change& change);

  double ratio_;
  Index capacity_;
  Index stored_ = 0;
  Rng rng_;
  std::vector<Subsample> subsamples_;
  bool tentative_ = false;
  std::vector<Change> changes_;
  Rng rng_before_;
  Index stored_before_ = 0;
};

}  // namespace bamddpg
