#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "bamddpg/learning/train.h"

using namespace bamddpg;

namespace {

// A two-state counter task: each episode lasts `length` steps, reward = action[0].
class CountingTask : public Environment {
 public:
  explicit CountingTask(int length) : length_(length) {}
  int stateSize() const override { return 2; }
  int actionSize() const override { return 1; }
  void reset(uint64_t seed, Scalar* state) override {
    steps_ = 0;
    seeds.push_back(seed);
    state[0] = 0;
    state[1] = static_cast<Scalar>(seed % 7);
  }
  StepResult step(const Scalar* action, Scalar* next) override {
    ++steps_;
    next[0] = static_cast<Scalar>(steps_);
    next[1] = 0;
    StepResult r;
    r.reward = action[0];
    r.truncated = steps_ >= length_;
    return r;
  }
  std::vector<uint64_t> seeds;

 private:
  int length_;
  int steps_ = 0;
};

EnsembleConfig tinyEnsemble(int members) {
  EnsembleConfig c;
  c.members = members;
  c.threads = 1;
  c.member.state_size = 2;
  c.member.action_size = 1;
  c.member.actor_hidden = {4};
  c.member.critic_hidden = {4};
  c.member.batch_size = 4;
  return c;
}

}  // namespace

TEST(Train, MembersTakeTurnsWithOneEnvironmentAndAreBoundWithSeveral) {
  EXPECT_EQ(actingMember(0, 0, 3, 1), 0);
  EXPECT_EQ(actingMember(4, 0, 3, 1), 1);
  EXPECT_EQ(actingMember(4, 2, 3, 3), 2);
}

TEST(Train, OneEnvironmentAlternatesMembersAndFillsTheSharedBuffer) {
  Ensemble ensemble(tinyEnsemble(3));
  CentralReplay replay(ReplayConfig{}, 2, 1, 3, 1);
  CountingTask task(10);
  TrainConfig config;
  config.episodes = 6;
  config.warmup_transitions = 5;
  std::vector<EpisodeRecord> records;
  trainBamddpg(ensemble, replay, {&task}, config, [&](const EpisodeRecord& r) { records.push_back(r); });
  ASSERT_EQ(records.size(), 6u);
  for (int e = 0; e < 6; ++e) {
    EXPECT_EQ(records[static_cast<size_t>(e)].member, e % 3);
    EXPECT_EQ(records[static_cast<size_t>(e)].steps, 10);
  }
  EXPECT_EQ(records.back().total_steps, 60);
  EXPECT_EQ(replay.size(), 60);
  // Updates start once 5 transitions are stored: 56 updates for every member.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ensemble.member(i).updates(), 56);

  // Two updates per step: twice as many, from the same steps.
  config.updates_per_step = 2;
  config.first_episode = 6;
  trainBamddpg(ensemble, replay, {&task}, config);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ensemble.member(i).updates(), 56 + 2 * 60);
  config.updates_per_step = 0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

TEST(Train, ARunInChunksLearnsExactlyAsOneRun) {
  Ensemble whole_ensemble(tinyEnsemble(3)), chunked_ensemble(tinyEnsemble(3));
  CentralReplay whole_replay(ReplayConfig{}, 2, 1, 3, 1), chunked_replay(ReplayConfig{}, 2, 1, 3, 1);
  CountingTask whole_task(4), chunked_task(4);
  TrainConfig config;
  config.episodes = 5;
  config.warmup_transitions = 5;
  std::vector<EpisodeRecord> whole, chunked;
  trainBamddpg(whole_ensemble, whole_replay, {&whole_task}, config,
               [&](const EpisodeRecord& r) { whole.push_back(r); });
  for (int first : {0, 2}) {
    TrainConfig chunk = config;
    chunk.first_episode = first;
    chunk.episodes = first == 0 ? 2 : 3;
    trainBamddpg(chunked_ensemble, chunked_replay, {&chunked_task}, chunk,
                 [&](const EpisodeRecord& r) { chunked.push_back(r); });
  }
  ASSERT_EQ(chunked.size(), whole.size());
  for (size_t e = 0; e < whole.size(); ++e) {
    EXPECT_EQ(chunked[e].episode, whole[e].episode);
    EXPECT_EQ(chunked[e].member, whole[e].member);
  }
  EXPECT_EQ(chunked_task.seeds, whole_task.seeds) << "episode k resets with episode k's seed";
  // The same noise, transitions and updates: the same weights.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(chunked_ensemble.member(i).actor().params(), whole_ensemble.member(i).actor().params()) << i;
    EXPECT_EQ(chunked_ensemble.member(i).critic().params(), whole_ensemble.member(i).critic().params()) << i;
  }
  config.first_episode = -1;
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

TEST(Train, SeveralEnvironmentsBindOneMemberEach) {
  Ensemble ensemble(tinyEnsemble(2));
  CentralReplay replay(ReplayConfig{}, 2, 1, 2, 1);
  CountingTask a(5), b(8);
  TrainConfig config;
  config.episodes = 2;
  config.warmup_transitions = 1;
  std::vector<EpisodeRecord> records;
  trainBamddpg(ensemble, replay, {&a, &b}, config, [&](const EpisodeRecord& r) { records.push_back(r); });
  ASSERT_EQ(records.size(), 4u);
  for (const EpisodeRecord& r : records) EXPECT_EQ(r.member, r.environment);
  EXPECT_EQ(replay.size(), 2 * (5 + 8));
  EXPECT_NE(a.seeds[0], b.seeds[0]);

  CountingTask c(3);
  EXPECT_THROW(trainBamddpg(ensemble, replay, {&a, &b, &c}, config), std::invalid_argument);
}

namespace {
// A CountingTask stepped on a thread of its own (as a simulator is), counting the steps under way.
class SimulatedTask : public CountingTask {
 public:
  SimulatedTask(int length, std::atomic<int>& stepping) : CountingTask(length), stepping_(stepping) {}
  bool waitsOnASimulator() const override { return true; }
  StepResult step(const Scalar* action, Scalar* next) override {
    ++stepping_;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    const StepResult r = CountingTask::step(action, next);
    --stepping_;
    return r;
  }

 private:
  std::atomic<int>& stepping_;
};
}  // namespace

// The save service's moment: between rounds, on the training thread, no environment steps.
TEST(Train, BetweenRoundsNoEnvironmentStepsAndTheCallerThreadRunsIt) {
  Ensemble ensemble(tinyEnsemble(2));
  CentralReplay replay(ReplayConfig{}, 2, 1, 2, 1);
  std::atomic<int> stepping{0};
  SimulatedTask a(5, stepping), b(8, stepping);
  TrainConfig config;
  config.episodes = 2;
  config.warmup_transitions = 1;
  int rounds = 0, while_stepping = 0, elsewhere = 0;
  const std::thread::id caller = std::this_thread::get_id();
  trainBamddpg(ensemble, replay, {&a, &b}, config, {}, nullptr, [&] {
    ++rounds;
    if (stepping.load() != 0) ++while_stepping;
    if (std::this_thread::get_id() != caller) ++elsewhere;
    EXPECT_TRUE(ensemble.member(0).actor().params().allFinite());
  });
  EXPECT_GE(rounds, 16) << "a round per step of the longer episodes";
  EXPECT_EQ(while_stepping, 0);
  EXPECT_EQ(elsewhere, 0);
}

TEST(Evaluate, EveryPolicyRunsTheSameEpisodes) {
  Ensemble ensemble(tinyEnsemble(2));
  ensemble.member(1).actor().params() = ensemble.member(0).actor().params();
  CountingTask task(4);
  const std::vector<PolicyScore> scores = evaluatePolicies(ensemble, task, 3, 9);
  ASSERT_EQ(scores.size(), 3u);
  EXPECT_EQ(scores[2].name, "aggregated");
  EXPECT_EQ(task.seeds.size(), 9u);
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(task.seeds[static_cast<size_t>(e)], task.seeds[static_cast<size_t>(3 + e)]);
    EXPECT_EQ(task.seeds[static_cast<size_t>(e)], task.seeds[static_cast<size_t>(6 + e)]);
  }
  // Identical members: every policy, the aggregate included, earns the same.
  EXPECT_FLOAT_EQ(static_cast<float>(scores[0].total_reward), static_cast<float>(scores[1].total_reward));
  EXPECT_FLOAT_EQ(static_cast<float>(scores[0].total_reward), static_cast<float>(scores[2].total_reward));
  EXPECT_DOUBLE_EQ(scores[0].average_steps, 4.0);
  const std::string md = scoresMarkdown(scores);
  EXPECT_NE(md.find("| aggregated | 3 |"), std::string::npos) << md;
  EXPECT_NE(scoresJson(scores).find("\"name\": \"subpolicy 2\""), std::string::npos);
}

namespace {
// Records every action it is given; 3-step episodes from one state, reward 0.
class RecordingTask : public Environment {
 public:
  explicit RecordingTask(int episode_steps = 3) : episode_steps_(episode_steps) {}
  int stateSize() const override { return 2; }
  int actionSize() const override { return 3; }
  void reset(uint64_t, Scalar* state) override {
    steps_ = 0;
    state[0] = 0.5f;
    state[1] = -0.5f;
  }
  StepResult step(const Scalar* action, Scalar* next) override {
    actions.emplace_back(action, action + 3);
    next[0] = 0.5f;
    next[1] = -0.5f;
    StepResult r;
    r.truncated = ++steps_ >= episode_steps_;
    return r;
  }
  std::vector<std::vector<Scalar>> actions;

 private:
  int episode_steps_;
  int steps_ = 0;
};

EnsembleConfig threeActions() {
  EnsembleConfig c = tinyEnsemble(1);
  c.member.action_size = 3;
  return c;
}

// No update ever runs, so the actor is the same at every step and the noise is action - mu(s).
TrainConfig withoutUpdates(int episodes) {
  TrainConfig config;
  config.episodes = episodes;
  config.warmup_transitions = 1000000;
  return config;
}
}  // namespace

TEST(Explore, TheStoredActionIsTheNoisyClippedOneTheEnvironmentGot) {
  Ensemble ensemble(threeActions());
  CentralReplay replay(ReplayConfig{}, 2, 3, 1, 1);
  RecordingTask task;
  TrainConfig config = withoutUpdates(2);
  // Dimension 0 is pushed far past the bound (clipped to 1), dimension 1 below it (-1),
  // dimension 2 gets small noise that keeps it inside.
  config.noise = {OuParams{0.15, 5.0, 0.1, 1.0}, OuParams{0.15, -5.0, 0.1, 1.0}, OuParams{0.15, 0.0, 0.05, 1.0}};
  trainBamddpg(ensemble, replay, {&task}, config);
  ASSERT_EQ(replay.size(), 6);
  const float state[2] = {0.5f, -0.5f};
  float mu[3];
  ensemble.act(0, state, mu);
  for (Index k = 0; k < 6; ++k) {
    const std::vector<Scalar>& given = task.actions[static_cast<size_t>(k)];
    for (int d = 0; d < 3; ++d) EXPECT_EQ(replay.buffer().action(k)[d], given[static_cast<size_t>(d)]) << k << " " << d;
    EXPECT_EQ(given[0], 1.0f);
    EXPECT_EQ(given[1], -1.0f);
    EXPECT_NE(given[2], mu[2]) << "noise was added";
    EXPECT_LE(std::abs(given[2]), 1.0f);
  }
}

TEST(Explore, EachEpisodeStartsAFreshOuProcessWithSigmaDecayedPerEpisode) {
  Ensemble ensemble(threeActions());
  CentralReplay replay(ReplayConfig{}, 2, 3, 1, 1);
  RecordingTask task;
  TrainConfig config = withoutUpdates(4);
  config.seed = 9;
  config.noise = {OuParams{0.3, 0.1, 0.2, 1.0}};
  config.noise_decay = 0.5;
  config.min_noise_scale = 0.3;  // episodes 0..3: sigma x 1, 0.5, 0.3, 0.3
  trainBamddpg(ensemble, replay, {&task}, config);
  const float state[2] = {0.5f, -0.5f};
  float mu[3];
  ensemble.act(0, state, mu);
  const double scales[4] = {1.0, 0.5, 0.3, 0.3};
  for (int episode = 0; episode < 4; ++episode) {
    // The process of episode k: started at mu, sigma scaled, drawing from episode k's own stream.
    OuParams p = config.noise.front();
    p.sigma *= scales[episode];
    OuNoise expected(std::vector<OuParams>(3, p));
    Rng rng(deriveSeed(deriveSeed(config.seed, 1000), static_cast<uint64_t>(episode)));
    for (int step = 0; step < 3; ++step) {
      const Vector& noise = expected.sample(rng);
      const std::vector<Scalar>& given = task.actions[static_cast<size_t>(3 * episode + step)];
      for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(given[static_cast<size_t>(d)], mu[d] + noise[d], 1e-6) << episode << " " << step << " " << d;
      }
    }
  }
}

TEST(Explore, TheGateReleasesItsDimensionInTheOtherStepsAndLeavesTheRestAlone) {
  Ensemble ensemble(threeActions());
  CentralReplay replay(ReplayConfig{1000}, 2, 3, 1, 1);
  RecordingTask task;
  TrainConfig config = withoutUpdates(100);
  config.noise = {OuParams{0.15, 0.0, 0.0, 1.0}};  // no noise: only the gate changes actions
  config.gated_dimension = 2;
  config.gate_keep_probability = 0.25;
  config.gate_released_value = -1.0;
  trainBamddpg(ensemble, replay, {&task}, config);
  const float state[2] = {0.5f, -0.5f};
  float mu[3];
  ensemble.act(0, state, mu);
  int kept = 0;
  for (const std::vector<Scalar>& given : task.actions) {
    EXPECT_EQ(given[0], mu[0]);
    EXPECT_EQ(given[1], mu[1]);
    if (given[2] == mu[2]) {
      ++kept;
    } else {
      EXPECT_EQ(given[2], -1.0f);
    }
  }
  // 300 steps at p = 0.25: 75 expected, a binomial standard deviation of 7.5.
  EXPECT_GT(kept, 50);
  EXPECT_LT(kept, 100);

  config.gated_dimension = 3;
  EXPECT_THROW(trainBamddpg(ensemble, replay, {&task}, config), std::invalid_argument);
  config.gated_dimension = 2;
  config.gate_keep_probability = 1.5;
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

// Pulses hold the gated dimension at full for pulse_steps steps: runs of whole pulses (one may be
// cut by the episode's end), in about the share of steps the rate gives, the rest untouched.
TEST(Explore, APulseHoldsItsDimensionForItsStepsAndTheGateOverridesIt) {
  Ensemble ensemble(threeActions());
  CentralReplay replay(ReplayConfig{1000}, 2, 3, 1, 1);
  constexpr int kEpisodeSteps = 40;
  RecordingTask task(kEpisodeSteps);
  TrainConfig config = withoutUpdates(50);
  config.noise = {OuParams{0.15, 0.0, 0.0, 1.0}};
  config.gated_dimension = 2;
  config.pulse_probability = 0.1;
  config.pulse_steps = 4;
  trainBamddpg(ensemble, replay, {&task}, config);
  const float state[2] = {0.5f, -0.5f};
  float mu[3];
  ensemble.act(0, state, mu);
  ASSERT_LT(mu[2], 0.99f);
  ASSERT_EQ(task.actions.size(), 50u * kEpisodeSteps);
  int pulsed = 0, run = 0;
  for (size_t t = 0; t < task.actions.size(); ++t) {
    const std::vector<Scalar>& given = task.actions[t];
    EXPECT_EQ(given[0], mu[0]);
    EXPECT_EQ(given[1], mu[1]);
    const bool in_pulse = given[2] == 1.0f;
    if (!in_pulse) {
      EXPECT_EQ(given[2], mu[2]);
    }
    pulsed += in_pulse;
    if (t % kEpisodeSteps == 0) run = 0;  // a new episode, no pulse yet
    run = in_pulse ? run + 1 : 0;
    const bool episode_ends = (t + 1) % kEpisodeSteps == 0;
    if (in_pulse && !episode_ends && task.actions[t + 1][2] != 1.0f) {
      EXPECT_EQ(run % 4, 0) << "a pulse of " << run << " steps ending at step " << t;
    }
  }
  // A pulse starts after a mean 9 free steps and lasts 4: 4 / 13 = 0.31 of the steps.
  EXPECT_GT(pulsed, 0.2 * task.actions.size());
  EXPECT_LT(pulsed, 0.42 * task.actions.size());

  RecordingTask gated(kEpisodeSteps);
  config.gate_keep_probability = 0.0;  // always released, pulse or not
  trainBamddpg(ensemble, replay, {&gated}, config);
  for (const std::vector<Scalar>& given : gated.actions) EXPECT_EQ(given[2], -1.0f);
  config.pulse_steps = 0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
}

namespace {
// Hands out a NaN reward at one step and an inf state at another, as a broken simulator might.
class FaultyTask : public CountingTask {
 public:
  FaultyTask() : CountingTask(20) {}
  StepResult step(const Scalar* action, Scalar* next) override {
    StepResult r = CountingTask::step(action, next);
    ++calls_;
    if (calls_ == 5) r.reward = std::numeric_limits<Scalar>::quiet_NaN();
    if (calls_ == 30) next[1] = std::numeric_limits<Scalar>::infinity();
    return r;
  }

 private:
  int calls_ = 0;
};
}  // namespace

TEST(Train, ANonFiniteStateOrRewardIsRefusedAndEndsItsEpisodeNotTheRun) {
  Ensemble ensemble(tinyEnsemble(2));
  ReplayConfig rc;
  rc.capacity = 1000;
  CentralReplay replay(rc, 2, 1, 2, 3);
  FaultyTask task;
  TrainConfig config;
  config.episodes = 4;
  config.warmup_transitions = 8;
  std::vector<int> steps;
  trainBamddpg(ensemble, replay, {&task}, config, [&](const EpisodeRecord& r) { steps.push_back(r.steps); });
  // Episode 0 ends at its 5th step (the NaN reward, call 5), episode 2 at its 5th (the inf
  // state, call 30 = 5 + 20 + 5); the others run their 20 steps.
  ASSERT_EQ(steps.size(), 4u) << "the run went on after the faults";
  EXPECT_EQ(steps[0], 5);
  EXPECT_EQ(steps[1], 20);
  EXPECT_EQ(steps[2], 5);
  EXPECT_EQ(steps[3], 20);
  EXPECT_EQ(replay.size(), 4 + 20 + 4 + 20) << "the two faulty transitions are not in the buffer";
  for (Index k = 0; k < replay.size(); ++k) {
    EXPECT_TRUE(std::isfinite(replay.buffer().reward(k)));
  }
  EXPECT_TRUE(ensemble.member(0).critic().params().allFinite());
}
