// The ensemble tests build when only its shape matters: a few one-layer members on one thread.
#pragma once

#include <cstdint>

#include "bamddpg/learning/ensemble.h"

namespace bamddpg_test {

inline bamddpg::EnsembleConfig smallEnsemble(int members, int state_size, int action_size, int hidden,
                                             uint64_t seed = 1) {
  bamddpg::EnsembleConfig config;
  config.members = members;
  config.threads = 1;
  config.seed = seed;
  config.member.state_size = state_size;
  config.member.action_size = action_size;
  config.member.actor_hidden = {hidden};
  config.member.critic_hidden = {hidden};
  return config;
}

}  // namespace bamddpg_test
