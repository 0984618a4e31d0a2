#include "bamddpg/learning/bootstrap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bamddpg {

namespace {
constexpr uint8_t kOut = 0;
constexpr uint8_t kIn = 1;
constexpr uint8_t kEmpty = 2;
}  // namespace

BootstrapSampler::BootstrapSampler(int members, Index capacity, double ratio, uint64_t seed)
    : ratio_(ratio), capacity_(capacity), rng_(seed) {
  if (members < 1)
    throw std::invalid_argument("bootstrap: number of members " + std::to_string(members) + " is below 1");
  if (capacity < 1) throw std::invalid_argument("bootstrap: capacity " + std::to_string(capacity) + " is below 1");
  if (!(ratio > 0.0 && ratio <= 1.0)) {
    throw std::invalid_argument("bootstrap: subsample ratio m/n = " + std::to_string(ratio) + " must be in (0, 1]");
  }
  subsamples_.resize(members);
  for (Subsample& s : subsamples_) {
    s.in.reserve(capacity);
    s.out.reserve(capacity);
    s.position.assign(capacity, -1);
    s.member_of.assign(capacity, kEmpty);
  }
}

Index BootstrapSampler::subsampleSize(Index stored) const {
  if (stored <= 0) return 0;
  const Index m = static_cast<Index>(std::llround(ratio_ * static_cast<double>(stored)));
  return std::clamp<Index>(m, 1, stored);
}

void BootstrapSampler::log(const Subsample& s, int32_t slot, int32_t position, uint8_t membership) {
  if (!tentative_) return;
  changes_.push_back(Change{static_cast<int32_t>(&s - subsamples_.data()), slot, position, membership});
}

void BootstrapSampler::append(Subsample& s, int32_t slot, uint8_t membership) {
  log(s, slot, -1, membership);
  std::vector<int32_t>& list = membership == kIn ? s.in : s.out;
  s.position[slot] = static_cast<int32_t>(list.size());
  s.member_of[slot] = membership;
  list.push_back(slot);
}

void BootstrapSampler::removeSlot(Subsample& s, int32_t slot) {
  log(s, slot, s.position[slot], s.member_of[slot]);
  std::vector<int32_t>& list = s.member_of[slot] == kIn ? s.in : s.out;
  const int32_t pos = s.position[slot];
  const int32_t last = list.back();
  list[pos] = last;
  s.position[last] = pos;
  list.pop_back();
  s.member_of[slot] = kEmpty;
  s.position[slot] = -1;
}

void BootstrapSampler::moveRandom(std::vector<int32_t>& from, Subsample& s, uint8_t to_membership) {
  std::uniform_int_distribution<size_t> pick(0, from.size() - 1);
  const int32_t slot = from[pick(rng_)];
  removeSlot(s, slot);
  append(s, slot, to_membership);
}

void BootstrapSampler::onInsert(Index slot_index, Index stored, bool overwrote) {
  const auto slot = static_cast<int32_t>(slot_index);
  const Index target = subsampleSize(stored);
  std::bernoulli_distribution include_new(static_cast<double>(target) / static_cast<double>(stored));
  for (Subsample& s : subsamples_) {
    // Induction: before this call S_i is a uniform subset of the stored slots. Dropping the
    // overwritten slot leaves a uniform subset of the other stored - 1 slots; the new slot joins
    // with probability m/n and random swaps bring the rest to the right size, which keeps S_i a
    // uniform m-subset of all n.
    if (overwrote && s.member_of[slot] != kEmpty) removeSlot(s, slot);
    const bool joins = include_new(rng_);
    const Index wanted_others = joins ? target - 1 : target;
    while (static_cast<Index>(s.in.size()) > wanted_others) moveRandom(s.in, s, kOut);
    while (static_cast<Index>(s.in.size()) < wanted_others) moveRandom(s.out, s, kIn);
    append(s, slot, joins ? kIn : kOut);
  }
  stored_ = stored;
}

void BootstrapSampler::beginTentative() {
  if (tentative_) throw std::logic_error("bootstrap: tentative inserts begun twice");
  tentative_ = true;
  changes_.clear();
  rng_before_ = rng_;
  stored_before_ = stored_;
}

void BootstrapSampler::commit() {
  tentative_ = false;
  changes_.clear();
}

// Inverts one change: an append by popping it again; a removal, which moved the list's last
// slot into the removed one's position, by moving that slot back to the end.
void BootstrapSampler::undo(const Change& change) {
  Subsample& s = subsamples_[static_cast<size_t>(change.member)];
  std::vector<int32_t>& list = change.membership == kIn ? s.in : s.out;
  if (change.position < 0) {
    list.pop_back();
    s.member_of[change.slot] = kEmpty;
    s.position[change.slot] = -1;
    return;
  }
  if (change.position < static_cast<int32_t>(list.size())) {
    const int32_t moved = list[change.position];
    s.position[moved] = static_cast<int32_t>(list.size());
    list.push_back(moved);
    list[change.position] = change.slot;
  } else {
    list.push_back(change.slot);
  }
  s.position[change.slot] = change.position;
  s.member_of[change.slot] = change.membership;
}

void BootstrapSampler::rollBack() {
  if (!tentative_) throw std::logic_error("bootstrap: roll-back without tentative inserts");
  for (auto change = changes_.rbegin(); change != changes_.rend(); ++change) undo(*change);
  rng_ = rng_before_;
  stored_ = stored_before_;
  commit();
}

void BootstrapSampler::sample(int member, Rng& rng, int count, Index* slots) const {
  const std::vector<int32_t>& in = subsamples_[member].in;
  std::uniform_int_distribution<size_t> pick(0, in.size() - 1);
  for (int k = 0; k < count; ++k) slots[k] = in[pick(rng)];
}

void BootstrapSampler::restore(Index stored, const std::vector<std::vector<int32_t>>& in_lists,
                               const std::vector<std::vector<int32_t>>& out_lists) {
  if (static_cast<int>(in_lists.size()) != members() || in_lists.size() != out_lists.size() || stored < 0 ||
      stored > capacity_) {
    throw std::invalid_argument("bootstrap: saved subsamples do not match this ensemble");
  }
  std::vector<Subsample> rebuilt(subsamples_.size());
  for (size_t i = 0; i < in_lists.size(); ++i) {
    const std::string who = "bootstrap: saved subsample of member " + std::to_string(i);
    if (static_cast<Index>(in_lists[i].size()) != subsampleSize(stored) ||
        static_cast<Index>(in_lists[i].size() + out_lists[i].size()) != stored) {
      throw std::invalid_argument(who + " has the wrong size");
    }
    Subsample& s = rebuilt[i];
    s.position.assign(capacity_, -1);
    s.member_of.assign(capacity_, kEmpty);
    s.in.reserve(capacity_);
    s.out.reserve(capacity_);
    for (uint8_t membership : {kIn, kOut}) {
      for (int32_t slot : membership == kIn ? in_lists[i] : out_lists[i]) {
        if (slot < 0 || slot >= stored || s.member_of[slot] != kEmpty) {
          throw std::invalid_argument(who + " has a slot out of range or twice");
        }
        append(s, slot, membership);
      }
    }
  }
  subsamples_ = std::move(rebuilt);
  stored_ = stored;
  commit();  // a restored state has no inserts to take back
}

}  // namespace bamddpg
