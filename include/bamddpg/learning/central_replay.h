// The replay buffer R of Algorithm 1 together with the members' m-out-of-n subsamples of it:
// storing a transition updates both, so they can never disagree.
#pragma once

#include "bamddpg/learning/bootstrap.h"
#include "bamddpg/learning/replay_buffer.h"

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

  // A round's transitions announced before the environments have returned them: the subsamples
  // take in `count` inserts now (tentatively), so that a member can draw its next minibatch while
  // the environments still step. A draw that avoids every announced slot is the draw it would
  // make after the round's stores, since the subsamples do not depend on what is stored. Ends
  // with storeAnnounced(); store() is refused meanwhile.
  void announce(int count);
  // Whether one of the announced transitions will be stored in `slot` (replacing what it holds).
  bool announced(Index slot) const;
  // The number of stored transitions once the announced ones are stored.
  Index announcedSize() const;
  // Stores the announced transitions, in order, and returns true. When their number is not the
  // announced one, or the buffer would refuse one of them (a NaN or inf), stores none, takes the
  // announcement back (the subsamples exactly as before announce()) and returns false.
  bool storeAnnounced(const std::vector<TransitionView>& transitions);
  // Takes an announcement back, if there is one (a round that ended by an exception).
  void withdrawAnnouncement();
  bool hasAnnouncement() const { return sampler_.tentative(); }

  const ReplayBuffer& buffer() const { return buffer_; }
  const BootstrapSampler& sampler() const { return sampler_; }
  ReplayBuffer& buffer() { return buffer_; }
  BootstrapSampler& sampler() { return sampler_; }
  Index size() const { return buffer_.size(); }

 private:
  ReplayBuffer buffer_;
  BootstrapSampler sampler_;
  Index announced_first_ = 0;
  Index announced_count_ = 0;
};

}  // namespace bamddpg
