#include "bamddpg/central_replay.h"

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
  const bool overwrites = buffer_.full();
  const Index slot = buffer_.add(transition);
  sampler_.onInsert(slot, buffer_.size(), overwrites);
  return slot;
}

}  // namespace bamddpg
