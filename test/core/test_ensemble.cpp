#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>
#include <utility>

#include "bamddpg/learning/ensemble.h"

using namespace bamddpg;

namespace {
EnsembleConfig smallConfig(int members, int threads) {
  EnsembleConfig config;
  config.members = members;
  config.threads = threads;
  config.seed = 17;
  config.member.state_size = 3;
  config.member.action_size = 2;
  config.member.actor_hidden = {16, 16};
  config.member.critic_hidden = {16, 16};
  config.member.batch_size = 8;
  return config;
}

void fillRandom(CentralReplay& replay, int count, uint64_t seed) {
  Rng rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int k = 0; k < count; ++k) {
    const float s[3] = {u(rng), u(rng), u(rng)};
    const float a[2] = {u(rng), u(rng)};
    const float s2[3] = {u(rng), u(rng), u(rng)};
    replay.store(TransitionView{s, a, u(rng), s2, k % 10 == 0});
  }
}
}  // namespace

TEST(Ensemble, AggregateIsTheMeanAndSpreadTheStdOfTheMembersActions) {
  Ensemble ensemble(smallConfig(4, 1));
  // Larger weights than the 3e-3 output init so the members' actions differ visibly.
  for (int i = 0; i < 4; ++i) ensemble.member(i).actor().params() *= 5.0f;
  const float state[3] = {0.3f, -0.7f, 0.1f};
  Eigen::MatrixXf actions(2, 4);
  for (int i = 0; i < 4; ++i) ensemble.act(i, state, actions.col(i).data());
  float mean[2], spread[2];
  ensemble.aggregateAct(state, mean, spread);
  for (int d = 0; d < 2; ++d) {
    const double m = actions.row(d).mean();
    const double var = (actions.row(d).array() - m).square().mean();
    EXPECT_NEAR(mean[d], m, 1e-6);
    EXPECT_NEAR(spread[d], std::sqrt(var), 1e-6);
  }
  EXPECT_GT(spread[0], 1e-3f) << "independently initialised members should disagree";
}

TEST(Ensemble, AggregateIsIdenticalOnOneOrSeveralActThreads) {
  EnsembleConfig config = smallConfig(7, 1);
  config.act_threads = 1;
  Ensemble alone(config);
  config.act_threads = 3;
  Ensemble shared(config);
  for (int i = 0; i < 7; ++i) {
    alone.member(i).actor().params() *= 5.0f;
    shared.member(i).actor().params() *= 5.0f;
  }
  Rng rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int k = 0; k < 200; ++k) {
    const float state[3] = {u(rng), u(rng), u(rng)};
    float mean_alone[2], spread_alone[2], mean_shared[2], spread_shared[2];
    alone.aggregateAct(state, mean_alone, spread_alone);
    shared.aggregateAct(state, mean_shared, spread_shared);
    ASSERT_EQ(alone.memberActions(), shared.memberActions()) << "state " << k;
    for (int d = 0; d < 2; ++d) {
      ASSERT_EQ(mean_alone[d], mean_shared[d]);
      ASSERT_EQ(spread_alone[d], spread_shared[d]);
    }
  }
}

TEST(Ensemble, AggregateSharesItsMembersOnlyWhenTheirWeightsOutgrowOneCoresCache) {
  EXPECT_EQ(Ensemble(smallConfig(4, 1)).actThreads(), 1);
  EnsembleConfig large = smallConfig(10, 1);
  large.member.actor_hidden = {300, 600};  // 10 x 0.76 MB of actor weights
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(Ensemble(large).actThreads(), std::min(cores, 10));
  large.act_threads = 1;
  EXPECT_EQ(Ensemble(large).actThreads(), 1);
  large.act_threads = 50;
  EXPECT_EQ(Ensemble(large).actThreads(), 10) << "at most one thread per member";
}

TEST(Ensemble, MembersAreInitialisedIndependently) {
  Ensemble ensemble(smallConfig(3, 1));
  EXPECT_NE(ensemble.member(0).actor().params(), ensemble.member(1).actor().params());
  EXPECT_NE(ensemble.member(1).critic().params(), ensemble.member(2).critic().params());
  EXPECT_EQ(ensemble.member(0).actor().params(), ensemble.member(0).actorTarget().params());
  EXPECT_EQ(ensemble.member(0).critic().params(), ensemble.member(0).criticTarget().params());
}

TEST(Ensemble, UpdatesAreIdenticalWithOneOrTwoThreadsAndInAnyOrderOfSubmission) {
  Ensemble serial(smallConfig(3, 1));
  Ensemble parallel(smallConfig(3, 2));
  Ensemble last_first(smallConfig(3, 2));
  ReplayConfig rc;
  rc.capacity = 500;
  CentralReplay replay(rc, 3, 2, 3, 5);
  fillRandom(replay, 300, 1);
  for (int step = 0; step < 20; ++step) {
    serial.updateAll(replay);
    parallel.updateAll(replay);
    last_first.updateAll(replay, 2);
  }
  EXPECT_EQ(serial.threads(), 1);
  EXPECT_EQ(parallel.threads(), 2);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(serial.member(i).actor().params(), parallel.member(i).actor().params());
    EXPECT_EQ(serial.member(i).actor().params(), last_first.member(i).actor().params());
    EXPECT_EQ(serial.member(i).criticTarget().params(), parallel.member(i).criticTarget().params());
    EXPECT_NE(serial.member(i).actor().params(), serial.member(i).actorTarget().params());
  }
  EXPECT_THROW(parallel.updateAll(replay, 3), std::out_of_range);
}

TEST(Ensemble, OverlappingUpdatesEqualPlainSequentialOnesWhileTheBufferChanges) {
  // The ensemble's updates run on workers while this thread keeps storing transitions; the
  // result must equal members updated one after the other with nothing in flight.
  const EnsembleConfig config = smallConfig(3, 2);
  Ensemble ensemble(config);
  std::vector<std::unique_ptr<DdpgMember>> reference;
  for (int i = 0; i < 3; ++i)
    reference.push_back(std::make_unique<DdpgMember>(config.member, deriveSeed(config.seed, i)));
  ReplayConfig rc;
  rc.capacity = 64;
  CentralReplay replay_a(rc, 3, 2, 3, 5), replay_b(rc, 3, 2, 3, 5);
  fillRandom(replay_a, 20, 1);
  fillRandom(replay_b, 20, 1);
  for (int step = 0; step < 60; ++step) {
    ensemble.updateAll(replay_a);
    for (int i = 0; i < 3; ++i) reference[static_cast<size_t>(i)]->update(replay_b.buffer(), replay_b.sampler(), i);
    fillRandom(replay_a, 1, 100 + step);  // wraps the ring while updates are in flight
    fillRandom(replay_b, 1, 100 + step);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(ensemble.member(i).actor().params(), reference[static_cast<size_t>(i)]->actor().params());
    EXPECT_EQ(ensemble.member(i).critic().params(), reference[static_cast<size_t>(i)]->critic().params());
  }
}

TEST(Ensemble, SoftUpdateMovesTargetsByTau) {
  EnsembleConfig config = smallConfig(1, 1);
  config.member.tau = 0.25;
  Ensemble ensemble(config);
  ReplayConfig rc;
  rc.capacity = 100;
  CentralReplay replay(rc, 3, 2, 1, 5);
  fillRandom(replay, 50, 2);
  const Vector before_target = ensemble.member(0).criticTarget().params();
  ensemble.updateAll(replay);
  const Vector expected = before_target + 0.25f * (ensemble.member(0).critic().params() - before_target);
  EXPECT_LT((ensemble.member(0).criticTarget().params() - expected).cwiseAbs().maxCoeff(), 1e-6f);
}

namespace {
// One member trained on one-step episodes from state 1 with random actions in [-1, 1] and the
// given reward of the action; returns the member after `updates` updates.
template <typename Reward>
std::unique_ptr<Ensemble> trainedOnOneStep(Reward reward, double penalty, int updates) {
  EnsembleConfig config = smallConfig(1, 1);
  config.member.state_size = 1;
  config.member.action_size = 1;
  config.member.batch_size = 32;
  config.member.actor_optimizer.learning_rate = 1e-3;
  config.member.tau = 0.05;
  config.member.actor_preactivation_penalty = penalty;
  auto ensemble = std::make_unique<Ensemble>(config);
  ReplayConfig rc;
  rc.capacity = 2000;
  rc.subsample_ratio = 1.0;
  CentralReplay replay(rc, 1, 1, 1, 5);
  Rng rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float state[1] = {1.0f};
  for (int k = 0; k < 2000; ++k) {
    const float a[1] = {u(rng)};
    replay.store(TransitionView{state, a, reward(a[0]), state, true});
  }
  for (int step = 0; step < updates; ++step) ensemble->updateAll(replay);
  ensemble->synchronize();
  return ensemble;
}

// The actor's output and its pre-activation at state 1.
std::pair<float, float> actionAndPreactivation(Ensemble& ensemble) {
  const DdpgMember::Net& actor = ensemble.member(0).actor();
  auto ws = actor.makeWorkspace(1);
  ws.input()(0, 0) = 1.0f;
  actor.forward(ws);
  return {ws.output()(0, 0), ws.output_preactivation(0, 0)};
}
}  // namespace

TEST(Ddpg, LearnsTheBestActionOfAOneStepTask) {
  // Reward -(a - target)^2: the critic must learn the parabola and the actor must climb it. A
  // sign error anywhere in eq. 4-6 sends the action to the wrong bound.
  const float target = 0.4f;
  auto ensemble = trainedOnOneStep([&](float a) { return -(a - target) * (a - target); }, 0.0, 3000);
  EXPECT_NEAR(actionAndPreactivation(*ensemble).first, target, 0.05f);
}

TEST(Ddpg, ThePreactivationPenaltyKeepsATanhActorOutOfSaturation) {
  // Reward = a: the best action is the bound +1, so a plain tanh actor is pushed into saturation.
  auto identity = [](float a) { return a; };
  const auto [plain_action, plain] = actionAndPreactivation(*trainedOnOneStep(identity, 0.0, 4000));
  const auto [held_action, held] = actionAndPreactivation(*trainedOnOneStep(identity, 0.01, 4000));
  // Plain DDPG drives z far out, where tanh' is ~0 and no gradient can bring it back; with the
  // penalty z settles where tanh'(z) dQ/da = 2 p z (about 2.3 here), close to the bound still.
  EXPECT_GT(plain, 5.0f);
  EXPECT_GT(plain_action, 0.999f);
  EXPECT_LT(held, 3.0f);
  EXPECT_GT(held_action, 0.95f);
}

TEST(Ddpg, DivergenceIsReportedBeforeAnyWeightChanges) {
  Ensemble ensemble(smallConfig(2, 2));
  ReplayConfig rc;
  rc.capacity = 100;
  CentralReplay replay(rc, 3, 2, 2, 5);
  fillRandom(replay, 50, 3);
  ensemble.member(1).criticTarget().params()[0] = std::numeric_limits<float>::quiet_NaN();
  const Vector critic_before = ensemble.member(1).critic().params();
  ensemble.updateAll(replay);  // returns at once: the error comes from the next wait
  EXPECT_THROW(ensemble.synchronize(), std::runtime_error);
  EXPECT_EQ(ensemble.member(1).critic().params(), critic_before);
}

TEST(Ensemble, RejectsInvalidConfiguration) {
  EnsembleConfig config = smallConfig(0, 1);
  EXPECT_THROW(Ensemble{config}, std::invalid_argument);
  config = smallConfig(2, 1);
  config.member.state_size = 0;
  EXPECT_THROW(Ensemble{config}, std::invalid_argument);
  config = smallConfig(2, 1);
  config.act_threads = -1;
  EXPECT_THROW(Ensemble{config}, std::invalid_argument);
  config = smallConfig(2, 1);
  config.member.tau = 0.0;
  EXPECT_THROW(Ensemble{config}, std::invalid_argument);
  config = smallConfig(2, 1);
  config.member.actor_hidden = {0};
  EXPECT_THROW(Ensemble{config}, std::invalid_argument);
  config = smallConfig(2, 1);
  config.member.actor_preactivation_penalty = -0.1;
  EXPECT_THROW(Ensemble{config}, std::invalid_argument);
  config.member.actor_preactivation_penalty = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Ensemble{config}, std::invalid_argument);
  Ensemble ok(smallConfig(2, 1));
  float s[3] = {0, 0, 0}, a[2];
  EXPECT_THROW(ok.act(2, s, a), std::out_of_range);
}
