// The averaged policy (policy_average_rate): each member keeps a Polyak average of its actor,
// which drives and is saved, while the online actor explores and learns exactly as without it.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <random>
#include <string>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/learning/train.h"
#include "member_probe.h"

using namespace bamddpg;
using namespace bamddpg::member_probe;

namespace {

EnsembleConfig smallEnsemble(double rate) {
  EnsembleConfig c;
  c.members = 2;
  c.threads = 1;
  c.seed = 3;
  c.member = smallMember();
  c.member.batch_size = 4;
  c.member.policy_average_rate = rate;
  return c;
}

// Two steps of the counter in state [step, 0]; the reward is the action.
class TwoStepTask : public Environment {
 public:
  int stateSize() const override { return kState; }
  int actionSize() const override { return kAction; }
  void reset(uint64_t, Scalar* state) override {
    steps_ = 0;
    state[0] = state[1] = 0;
  }
  StepResult step(const Scalar* action, Scalar* next) override {
    next[0] = static_cast<Scalar>(++steps_);
    next[1] = action[0];
    StepResult r;
    r.reward = action[0];
    r.truncated = steps_ >= 6;
    return r;
  }

 private:
  int steps_ = 0;
};

void fill(CentralReplay& replay) {
  Rng rng(6);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int k = 0; k < 20; ++k) {
    const float s[kState] = {u(rng), u(rng)}, a[kAction] = {u(rng)}, s2[kState] = {u(rng), u(rng)};
    replay.store(TransitionView{s, a, u(rng), s2, false});
  }
}

float output(DdpgMember& member, bool online, const float* s) {
  float a = 0;
  if (online) {
    member.actOnline(s, &a);
  } else {
    member.act(s, &a);
  }
  return a;
}

class PolicyAverageFile : public ::testing::Test {
 protected:
  void TearDown() override { std::remove(path_.c_str()); }
  std::string path_ = ::testing::TempDir() + "bamddpg_policy_average_" + std::to_string(::getpid()) + ".ckpt";
};

}  // namespace

TEST(PolicyAverage, StartsAsTheActorAndFollowsItByTheRateAfterEachActorStep) {
  DdpgConfig config = smallMember();
  config.policy_average_rate = 0.25;
  config.policy_delay = 2;
  DdpgMember member = memberWithDistinctTargets(config);
  ASSERT_TRUE(member.hasPolicyAverage());
  member.policy().params() = member.actor().params();
  const Record rec;
  CentralReplay replay = replayOf(rec, false);

  Vector average = member.policy().params();
  member.update(replay.buffer(), replay.sampler(), 0);  // critic step 1: no actor step
  EXPECT_EQ(member.policy().params(), average);
  member.update(replay.buffer(), replay.sampler(), 0);  // critic step 2: the actor steps
  ASSERT_NE(member.actor().params(), average) << "the actor must have moved for the test to tell";
  average += 0.25f * (member.actor().params() - average);
  EXPECT_LT((member.policy().params() - average).cwiseAbs().maxCoeff(), 1e-7f);

  // act() drives the average, actOnline() the actor.
  EXPECT_EQ(output(member, false, rec.s), actorOutput(member.policy(), rec.s));
  EXPECT_EQ(output(member, true, rec.s), actorOutput(member.actor(), rec.s));
  EXPECT_NE(output(member, false, rec.s), output(member, true, rec.s));
}

TEST(PolicyAverage, WithoutARateThePolicyIsTheActor) {
  DdpgMember member(smallMember(), 4);
  EXPECT_FALSE(member.hasPolicyAverage());
  EXPECT_EQ(&member.policy(), &member.actor());
  DdpgConfig bad = smallMember();
  for (double rate : {-0.1, 1.5}) {
    bad.policy_average_rate = rate;
    EXPECT_THROW(DdpgMember(bad, 4), std::invalid_argument) << rate;
  }
}

TEST(PolicyAverage, TrainingLearnsTheSameWithOrWithoutTheAverage) {
  std::vector<EpisodeRecord> plain_episodes, averaged_episodes;
  Ensemble plain(smallEnsemble(0.0)), averaged(smallEnsemble(0.05));
  for (auto* run : {&plain, &averaged}) {
    CentralReplay replay(ReplayConfig{}, kState, kAction, 2, 1);
    TwoStepTask task;
    TrainConfig config;
    config.episodes = 8;
    config.warmup_transitions = 4;
    auto& episodes = run == &plain ? plain_episodes : averaged_episodes;
    trainBamddpg(*run, replay, {&task}, config, [&](const EpisodeRecord& r) { episodes.push_back(r); });
  }
  ASSERT_EQ(plain_episodes.size(), averaged_episodes.size());
  for (size_t e = 0; e < plain_episodes.size(); ++e) {
    EXPECT_EQ(plain_episodes[e].total_reward, averaged_episodes[e].total_reward) << "episode " << e;
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(plain.member(i).actor().params(), averaged.member(i).actor().params());
    EXPECT_EQ(plain.member(i).critic().params(), averaged.member(i).critic().params());
    EXPECT_NE(averaged.member(i).policy().params(), averaged.member(i).actor().params());
  }
}

TEST_F(PolicyAverageFile, ARunsCheckpointKeepsTheAverageAndActorsFilesHoldIt) {
  Ensemble trained(smallEnsemble(0.1));
  CentralReplay replay(ReplayConfig{}, kState, kAction, 2, 1);
  fill(replay);
  for (int step = 0; step < 4; ++step) trained.updateAll(replay);
  saveCheckpoint(path_, trained, &replay);
  const CheckpointInfo info = inspectCheckpoint(path_);
  EXPECT_TRUE(info.policy_average);
  EXPECT_EQ(info.policy_average_rate, 0.1);
  // A driver builds its ensemble from the file alone: it keeps and drives the averages.
  Ensemble driven(ensembleConfigFor(info));
  loadCheckpoint(path_, driven);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(driven.member(i).policy().params(), trained.member(i).policy().params()) << i;

  EnsembleConfig other = smallEnsemble(0.1);
  other.seed = 8;
  Ensemble loaded(other);
  CentralReplay loaded_replay(ReplayConfig{}, kState, kAction, 2, 7);
  loadCheckpoint(path_, loaded, &loaded_replay);
  for (int step = 0; step < 3; ++step) {
    trained.updateAll(replay);
    loaded.updateAll(loaded_replay);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(loaded.member(i).policy().params(), trained.member(i).policy().params()) << i;
    EXPECT_EQ(loaded.member(i).actor().params(), trained.member(i).actor().params()) << i;
  }

  // Into members that keep no average, and the other way round: refused, with the reason.
  Ensemble plain(smallEnsemble(0.0));
  const Vector before = plain.member(0).actor().params();
  try {
    loadCheckpoint(path_, plain);
    ADD_FAILURE() << "averaged actors were loaded into members that keep none";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("holds averaged actors"), std::string::npos) << e.what();
  }
  EXPECT_EQ(plain.member(0).actor().params(), before);
  saveCheckpoint(path_, plain);
  EXPECT_FALSE(inspectCheckpoint(path_).policy_average);
  EXPECT_THROW(loadCheckpoint(path_, loaded), CheckpointError);

  // An actors file holds what drives: the average, loaded as a plain ensemble's actors.
  saveActors(path_, trained);
  EXPECT_FALSE(inspectCheckpoint(path_).policy_average);
  loadCheckpoint(path_, plain);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(plain.member(i).actor().params(), trained.member(i).policy().params()) << i;
  ASSERT_NE(trained.member(0).policy().params(), trained.member(0).actor().params());
}
