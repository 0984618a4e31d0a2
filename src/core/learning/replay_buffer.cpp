#include "bamddpg/learning/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bamddpg {

namespace {
bool allFinite(const Scalar* values, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) return false;
  }
  return true;
}
}  // namespace

ReplayBuffer::ReplayBuffer(Index capacity, int state_size, int action_size)
    : capacity_(capacity), state_size_(state_size), action_size_(action_size) {
  if (capacity < 1) throw std::invalid_argument("replay capacity " + std::to_string(capacity) + " is below 1");
  if (state_size < 1) throw std::invalid_argument("replay state size " + std::to_string(state_size) + " is below 1");
  if (action_size < 1) {
    throw std::invalid_argument("replay action size " + std::to_string(action_size) + " is below 1");
  }
  record_size_ = 2 * state_size_ + action_size_ + 2;
  data_.assign(static_cast<size_t>(capacity_ * record_size_), Scalar(0));
}

bool ReplayBuffer::accepts(const TransitionView& t) const {
  return t.steps >= 1 && allFinite(t.state, state_size_) && allFinite(t.action, action_size_) &&
         std::isfinite(t.reward) && allFinite(t.next_state, state_size_);
}

Index ReplayBuffer::add(const TransitionView& t) {
  if (!accepts(t)) {
    throw std::invalid_argument(t.steps < 1
                                    ? "replay buffer: refused a transition of " + std::to_string(t.steps) + " steps"
                                    : "replay buffer: refused a transition with a NaN or infinite value");
  }
  const Index slot = next_;
  Scalar* out = data_.data() + slot * record_size_;
  out = std::copy(t.state, t.state + state_size_, out);
  out = std::copy(t.action, t.action + action_size_, out);
  *out++ = t.reward;
  out = std::copy(t.next_state, t.next_state + state_size_, out);
  *out = endOf(t.steps, t.terminal);
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  return slot;
}

void ReplayBuffer::restore(std::vector<Scalar> records, Index size, Index next_slot) {
  if (static_cast<Index>(records.size()) != capacity_ * record_size_ || size < 0 || size > capacity_ || next_slot < 0 ||
      next_slot >= capacity_ || (size < capacity_ && next_slot != size)) {
    throw std::invalid_argument("replay buffer: restored contents do not fit capacity " + std::to_string(capacity_));
  }
  data_ = std::move(records);
  size_ = size;
  next_ = next_slot;
}

}  // namespace bamddpg
