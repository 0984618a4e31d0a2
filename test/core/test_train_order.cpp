// The training loop overlaps work that Algorithm 1 writes one after another: environments step
// side by side, and a member's update starts while the environments still step, drawing its
// minibatch from the replay's announcement of the round's transitions. None of it may change what
// is learnt: trainBamddpg must end with the weights of Algorithm 1 written out sequentially.
#include <gtest/gtest.h>

#include <deque>
#include <stdexcept>

#include "bamddpg/learning/train.h"

using namespace bamddpg;

namespace {

// A task whose states and rewards follow the actions, so that any difference in an update shows
// in the trajectories and the final weights. Episodes last `length` steps.
class FollowingTask : public Environment {
 public:
  FollowingTask(int length, bool simulator) : length_(length), simulator_(simulator) {}
  int stateSize() const override { return 2; }
  int actionSize() const override { return 1; }
  bool waitsOnASimulator() const override { return simulator_; }
  void reset(uint64_t seed, Scalar* state) override {
    steps_ = 0;
    state[0] = 0;
    state[1] = static_cast<Scalar>(seed % 5) * Scalar(0.1);
    last_ = state[1];
  }
  StepResult step(const Scalar* action, Scalar* next) override {
    if (++steps_ == fail_at_) throw std::runtime_error("the simulator died");
    next[0] = static_cast<Scalar>(steps_) * Scalar(0.1);
    next[1] = Scalar(0.5) * last_ + action[0];
    StepResult r;
    r.reward = action[0] - Scalar(0.3) * next[1] * next[1];
    r.truncated = steps_ >= length_;
    last_ = next[1];
    return r;
  }
  int fail_at_ = -1;

 private:
  int length_;
  bool simulator_;
  int steps_ = 0;
  Scalar last_ = 0;
};

struct Setting {
  const char* name;
  std::vector<int> lengths;  // one environment per entry
  int updates_per_step;
  bool td3;
  int n_step = 1;
};

EnsembleConfig ensembleFor(const Setting& s) {
  EnsembleConfig c;
  c.members = 3;
  c.threads = 2;
  c.member.state_size = 2;
  c.member.action_size = 1;
  c.member.actor_hidden = {6};
  c.member.critic_hidden = {6};
  c.member.batch_size = 4;
  if (s.td3) {
    c.member.twin_critics = true;
    c.member.target_noise = 0.2;
    c.member.policy_delay = 2;
  }
  return c;
}

TrainConfig trainFor(const Setting& s) {
  TrainConfig c;
  c.episodes = 7;
  c.warmup_transitions = 6;
  c.updates_per_step = s.updates_per_step;
  c.n_step = s.n_step;
  c.noise = {OuParams{0.15, 0.0, 0.0, 1.0}};  // no exploration noise: the reference needs none
  c.seed = 5;
  return c;
}

// Small enough to wrap, so that announced slots also overwrite old transitions; with minibatches
// of 4 from subsamples of at most 12, some updates draw a transition of their own round and wait.
ReplayConfig replayFor() {
  ReplayConfig c;
  c.capacity = 24;
  return c;
}

// A step whose n-step return is not whole yet.
struct PendingStep {
  Vector state, action;
  Scalar reward;
};

// The oldest pending step's transition to `next` over every pending reward, summed in double.
void storeOldest(CentralReplay& replay, std::deque<PendingStep>& pending, const Vector& next, bool terminal,
                 double gamma) {
  double sum = 0.0, discount = 1.0;
  for (const PendingStep& step : pending) {
    sum += discount * step.reward;
    discount *= gamma;
  }
  const PendingStep& oldest = pending.front();
  replay.store(TransitionView{oldest.state.data(), oldest.action.data(), static_cast<Scalar>(sum), next.data(),
                              terminal, static_cast<int>(pending.size())});
  pending.pop_front();
}

// Algorithm 1, one thing after another: every environment acts and steps, the transitions are
// stored in environment order, then every member is updated; with n-step returns a step's
// transition is stored once n rewards follow it, and an ended episode's last, shorter ones after
// the updates.
void sequentialAlgorithm1(Ensemble& ensemble, CentralReplay& replay, const std::vector<Environment*>& envs,
                          const TrainConfig& config) {
  const int n = static_cast<int>(envs.size());
  const double gamma = ensemble.config().member.gamma;
  std::vector<std::deque<PendingStep>> pending(envs.size());
  std::vector<Vector> state(envs.size(), Vector::Zero(2)), next = state, action(envs.size(), Vector::Zero(1));
  std::vector<int> member(envs.size());
  std::vector<bool> running(envs.size());
  std::vector<StepResult> result(envs.size());
  for (int episode = 0; episode < config.episodes; ++episode) {
    for (int k = 0; k < n; ++k) {
      member[k] = actingMember(episode, k, ensemble.size(), n);
      envs[k]->reset(deriveSeed(config.seed, (static_cast<uint64_t>(episode) << 8) + static_cast<uint64_t>(k)),
                     state[k].data());
      running[k] = true;
    }
    for (;;) {
      bool any = false;
      for (int k = 0; k < n; ++k) {
        if (!running[k]) continue;
        any = true;
        ensemble.act(member[k], state[k].data(), action[k].data());
        action[k] = (action[k] + Vector::Zero(1)).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
        result[k] = envs[k]->step(action[k].data(), next[k].data());
      }
      if (!any) break;
      std::vector<int> ended;
      for (int k = 0; k < n; ++k) {
        if (!running[k]) continue;
        pending[k].push_back(PendingStep{state[k], action[k], result[k].reward});
        if (static_cast<int>(pending[k].size()) == config.n_step) {
          storeOldest(replay, pending[k], next[k], result[k].terminal, gamma);
        }
        std::swap(state[k], next[k]);
        running[k] = !result[k].done();
        if (!running[k]) ended.push_back(k);
      }
      if (replay.size() >= config.warmup_transitions) {
        for (int u = 0; u < config.updates_per_step; ++u) ensemble.updateAll(replay, member[0]);
      }
      for (int k : ended) {
        while (!pending[k].empty()) storeOldest(replay, pending[k], state[k], result[k].terminal, gamma);
      }
    }
  }
}

std::vector<Environment*> pointers(std::vector<FollowingTask>& tasks) {
  std::vector<Environment*> p;
  for (FollowingTask& t : tasks) p.push_back(&t);
  return p;
}

std::vector<FollowingTask> tasksFor(const Setting& s) {
  std::vector<FollowingTask> tasks;
  for (int length : s.lengths) tasks.emplace_back(length, s.lengths.size() > 1);
  return tasks;
}

}  // namespace

TEST(TrainOrder, TrainingEndsWithTheWeightsOfAlgorithm1StepByStep) {
  const std::vector<Setting> settings{
      {"one environment, members taking turns", {11}, 1, false},
      {"one environment, 2 updates per step, TD3", {11}, 2, true},
      {"three races side by side", {6, 9, 13}, 1, false},
      {"three races side by side, 2 updates per step, TD3", {6, 9, 13}, 2, true},
      {"one environment, 3-step returns", {11}, 1, false, 3},
      {"three races side by side, 4-step returns, TD3", {6, 9, 13}, 2, true, 4},
  };
  for (const Setting& s : settings) {
    SCOPED_TRACE(s.name);
    Ensemble trained(ensembleFor(s)), reference(ensembleFor(s));
    CentralReplay trained_replay(replayFor(), 2, 1, 3, 8), reference_replay(replayFor(), 2, 1, 3, 8);
    std::vector<FollowingTask> trained_tasks = tasksFor(s), reference_tasks = tasksFor(s);
    trainBamddpg(trained, trained_replay, pointers(trained_tasks), trainFor(s));
    sequentialAlgorithm1(reference, reference_replay, pointers(reference_tasks), trainFor(s));
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(trained.member(i).actor().params(), reference.member(i).actor().params()) << "member " << i;
      EXPECT_EQ(trained.member(i).critic().params(), reference.member(i).critic().params()) << "member " << i;
      EXPECT_EQ(trained.member(i).rng(), reference.member(i).rng()) << "member " << i;
    }
    EXPECT_EQ(trained_replay.buffer().records(), reference_replay.buffer().records());
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(trained_replay.sampler().subsample(i), reference_replay.sampler().subsample(i));
  }
}

// A simulator that dies mid-round ends the run with its error, and the replay the run would save
// then holds exactly the transitions stored before that round: no announced slot is left in the
// subsamples (which would make the checkpoint unloadable).
TEST(TrainOrder, ARoundEndedByAnErrorLeavesNoAnnouncedTransitions) {
  const Setting s{"three races", {6, 9, 13}, 1, false};
  Ensemble ensemble(ensembleFor(s));
  CentralReplay replay(replayFor(), 2, 1, 3, 8);
  std::vector<FollowingTask> tasks = tasksFor(s);
  tasks[1].fail_at_ = 4;  // the fourth step of race 1's first episode
  EXPECT_THROW(trainBamddpg(ensemble, replay, pointers(tasks), trainFor(s)), std::runtime_error);
  EXPECT_FALSE(replay.hasAnnouncement());
  EXPECT_EQ(replay.size(), 3 * 3) << "three rounds of three races were stored";
  EXPECT_EQ(replay.sampler().stored(), replay.size());
  BootstrapSampler copy = replay.sampler();
  std::vector<std::vector<int32_t>> in, out;
  for (int i = 0; i < 3; ++i) {
    in.push_back(copy.subsample(i));
    out.push_back(copy.complement(i));
  }
  EXPECT_NO_THROW(copy.restore(replay.size(), in, out)) << "the subsamples are those of the stored transitions";
}
