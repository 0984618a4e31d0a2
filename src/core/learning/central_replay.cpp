#include "bamddpg/learning/central_replay.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace bamddpg {

void ReplayConfig::validate() const {
  if (capacity < 1) throw std::invalid_argument("replay.capacity " + std::to_string(capacity) + " is below 1");
  if (!(subsample_ratio > 0.0 && subsample_ratio <= 1.0)) {
    throw std::invalid_argument("replay.subsample_ratio (m/n) " + std::to_string(subsample_ratio) +
                                " must be in (0, 1]");
  }
}

CentralReplay::CentralReplay(const ReplayConfig& config, int state_size, int action_size, int members, uint64_t seed)
    : buffer_((config.validate(), config.capacity), state_size, action_size),
      sampler_(members, config.capacity, config.subsample_ratio, seed) {}

Index CentralReplay::store(const TransitionView& transition) {
  if (sampler_.tentative()) throw std::logic_error("replay: store() while transitions are announced");
  const bool overwrites = buffer_.full();
  const Index slot = buffer_.add(transition);
  sampler_.onInsert(slot, buffer_.size(), overwrites);
  return slot;
}

void CentralReplay::announce(int count) {
  if (count < 0) throw std::invalid_argument("replay: cannot announce " + std::to_string(count) + " transitions");
  sampler_.beginTentative();
  announced_first_ = buffer_.nextSlot();
  announced_count_ = count;
  Index stored = buffer_.size();
  for (Index k = 0; k < count; ++k) {
    const bool overwrites = stored == buffer_.capacity();
    stored = std::min(stored + 1, buffer_.capacity());
    sampler_.onInsert((announced_first_ + k) % buffer_.capacity(), stored, overwrites);
  }
}

bool CentralReplay::announced(Index slot) const {
  const Index capacity = buffer_.capacity();
  return (slot - announced_first_ + capacity) % capacity < std::min(announced_count_, capacity);
}

Index CentralReplay::announcedSize() const { return std::min(buffer_.size() + announced_count_, buffer_.capacity()); }

bool CentralReplay::storeAnnounced(const std::vector<TransitionView>& transitions) {
  if (!sampler_.tentative()) throw std::logic_error("replay: storeAnnounced() without announce()");
  const bool storable = static_cast<Index>(transitions.size()) == announced_count_ &&
                        std::all_of(transitions.begin(), transitions.end(),
                                    [this](const TransitionView& t) { return buffer_.accepts(t); });
  if (!storable) {
    withdrawAnnouncement();
    return false;
  }
  announced_count_ = 0;
  for (const TransitionView& t : transitions) buffer_.add(t);
  sampler_.commit();
  return true;
}

void CentralReplay::withdrawAnnouncement() {
  if (!sampler_.tentative()) return;
  sampler_.rollBack();
  announced_count_ = 0;
}

}  // namespace bamddpg
