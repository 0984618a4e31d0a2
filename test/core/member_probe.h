// One small DDPG member and a replay of one known record, shared by the tests of the update's
// equations (DDPG's eq. 4-6 and TD3's additions): every minibatch is that record, so each
// expected value can be computed here from the member's own networks.
#pragma once

#include <cmath>
#include <random>

#include "bamddpg/learning/central_replay.h"
#include "bamddpg/learning/ddpg_member.h"

namespace bamddpg {
namespace member_probe {

constexpr int kState = 2;
constexpr int kAction = 1;

inline DdpgConfig smallMember() {
  DdpgConfig c;
  c.state_size = kState;
  c.action_size = kAction;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.batch_size = 1;
  c.gamma = 0.9;
  c.tau = 0.2;
  return c;
}

struct Record {
  float s[kState] = {0.4f, -0.7f};
  float a[kAction] = {0.9f};  // far from mu(s), which starts near 0
  float r = 0.5f;
  float s2[kState] = {-0.2f, 0.3f};
};

// The replay holds one record, so every minibatch is that record.
// `steps`: the environment steps the record spans (an n-step return).
inline CentralReplay replayOf(const Record& record, bool terminal, int steps = 1) {
  ReplayConfig rc;
  rc.capacity = 1;
  rc.subsample_ratio = 1.0;
  CentralReplay replay(rc, kState, kAction, 1, 3);
  replay.store(TransitionView{record.s, record.a, record.r, record.s2, terminal, steps});
  return replay;
}

inline float actorOutput(const DdpgMember::Net& actor, const float* s) {
  auto ws = actor.makeWorkspace(1);
  ws.input() << s[0], s[1];
  actor.forward(ws);
  return ws.output()(0, 0);
}

inline float criticOutput(const DdpgMember::Net& critic, const float* s, float a) {
  auto ws = critic.makeWorkspace(1);
  ws.input() << s[0], s[1], a;
  critic.forward(ws);
  return ws.output()(0, 0);
}

// A member whose targets differ from its online networks, as they do after some training: a
// critic that bootstrapped from the online networks would then get another target.
inline DdpgMember memberWithDistinctTargets(const DdpgConfig& config = smallMember()) {
  DdpgMember member(config, 11);
  Rng rng(5);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (Index i = 0; i < member.actorTarget().numParams(); ++i) member.actorTarget().params()[i] += u(rng);
  for (Index i = 0; i < member.criticTarget().numParams(); ++i) member.criticTarget().params()[i] += u(rng);
  for (Index i = 0; i < member.actor().numParams(); ++i) member.actor().params()[i] += 0.5f * u(rng);
  // A critic far from its near-zero start, so that dQ/da is large enough to check.
  for (Index i = 0; i < member.critic().numParams(); ++i) member.critic().params()[i] += u(rng);
  return member;
}

}  // namespace member_probe
}  // namespace bamddpg
