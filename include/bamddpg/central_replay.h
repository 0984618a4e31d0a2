// The replay buffer R of Algorithm 1 together with the members' m-out-of-n subsamples of it:
// storing a transition updates both, so they can never disagree.
#pragma once

#include "bamddpg/bootstrap.h"
#include "bamddpg/replay_buffer.h"

namespace bamddpg {

struct ReplayConfig {
  Index capacity = 100000;
  // m/n of the bootstrap. 0.5 by default: each member still learns from half of all experience
  // (so it is not data-starved early in training), while two members' subsamples overlap in only
  // a quarter of the buffer, which is what decorrelates their value estimates. 1 = plain DDPG.
  double subsample_ratio = 0.5;
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

class CentralReplay {
 public:
  CentralReplay(const ReplayConfig& config, int state_size, int action_size, int members, uint64_t seed);

  // Stores one transition (throws std::invalid_argument on a non-finite value, storing nothing).
  Index store(const TransitionView& transition);

  const ReplayBuffer& buffer() const { return buffer_; }
  const BootstrapSampler& sampler() const { return sampler_; }
  ReplayBuffer& buffer() { return buffer_; }
  BootstrapSampler& sampler() { return sampler_; }
  Index size() const { return buffer_.size(); }

 private:
  ReplayBuffer buffer_;
  BootstrapSampler sampler_;
};

}  // namespace bamddpg
