// One DDPG actor-critic pair with its target networks (paper eq. 2-6).
//
// The critic takes the action at its input, Q([s; a]), so each of its layers is one matrix product
// and the gradient dQ/da is the tail of the input gradient. The actor's output activation bounds
// the action (tanh: [-1, 1]).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bamddpg/learning/adam.h"
#include "bamddpg/learning/bootstrap.h"
#include "bamddpg/learning/mlp.h"
#include "bamddpg/learning/replay_buffer.h"

namespace bamddpg {

struct DdpgConfig {
  int state_size = 0;
  int action_size = 0;
  std::vector<int> actor_hidden{300, 600};
  std::vector<int> critic_hidden{300, 600};
  Activation actor_output = Activation::kTanh;
  AdamConfig actor_optimizer{1e-4};
  AdamConfig critic_optimizer{1e-3};
  double gamma = 0.99;
  double tau = 0.001;
  int batch_size = 64;
  // A terminal transition's target is r alone (no bootstrap from s'); time-limit ends are not terminal.
  bool terminal_masking = true;
  // Weight of mean |z|^2 in the actor's loss, z its output pre-activations: keeps a tanh actor
  // from saturating (0: the plain DDPG actor loss -Q).
  double actor_preactivation_penalty = 0.0;
  // Weight of mean |mu(s) - mu(s')|^2 in the actor's loss, s' the record's next state (the
  // temporal term of CAPS, Mysore et al. 2021): an actor whose action jumps between successive
  // states (steering from lock to lock at speed) pays for it; the critic's objective is unchanged.
  double actor_smoothness = 0.0;
  // TD3's three additions to DDPG (Fujimoto et al. 2018), each off by default, against the
  // critic's overestimation: an actor that climbs a critic's error (say, a brake the replay barely
  // shows) drives worse than the critic believes, and the ensemble's mean hides it.
  // Two critics; eq. 4's target takes the smaller of their target values (clipped double Q).
  bool twin_critics = false;
  // Target policy smoothing: mu'(s') + clip(N(0, target_noise), +-target_noise_clip), kept in the
  // action bounds, so the target is a value of nearby actions rather than of one sharp peak.
  double target_noise = 0.0;
  double target_noise_clip = 0.5;
  // The actor and its target take one step (eq. 5, 6) per policy_delay critic steps.
  int policy_delay = 1;
  // Polyak averaging of the actor for the member's policy: after every actor step
  // average += rate * (actor - average), and the average is what act() and the saved actors
  // drive. The online actor still explores and learns, so training is the same with or without
  // it; the average smooths the policy's swings between successive lap checks. 0: no average,
  // act() is the online actor.
  double policy_average_rate = 0.0;

  MlpShape actorShape() const;
  MlpShape criticShape() const;
  // Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

struct UpdateStats {
  double critic_loss = 0.0;    // mean squared TD error before the step
  double mean_q = 0.0;         // mean Q(s, a) of the minibatch before the step
  bool actor_stepped = false;  // false on the critic-only steps of a policy delay
  double actor_q = 0.0;        // the actor's objective: mean Q(s, mu(s)) before its step
};

// Sums of UpdateStats over updates, for per-episode means.
struct UpdateTotals {
  double critic_loss = 0.0, mean_q = 0.0, actor_q = 0.0;
  long critic_steps = 0, actor_steps = 0;
  void add(const UpdateStats& s);
  void add(const UpdateTotals& t);
  double meanCriticLoss() const { return critic_steps ? critic_loss / critic_steps : 0.0; }
  double meanQ() const { return critic_steps ? mean_q / critic_steps : 0.0; }
  double meanActorQ() const { return actor_steps ? actor_q / actor_steps : 0.0; }
};

class DdpgMember {
 public:
  using Net = Mlp<Scalar>;

  // Initialises actor and critic from `seed` and copies them into the targets.
  DdpgMember(const DdpgConfig& config, uint64_t seed);

  // The member's policy for one state: the averaged actor when policy_average_rate > 0, else
  // mu(s). Uses a private buffer: one caller at a time (with actOnline()).
  void act(const Scalar* state, Scalar* action);
  // The online actor mu(s), which explores in training and learns.
  void actOnline(const Scalar* state, Scalar* action);

  // The buffers of one update. Any member of the same shape can use them: a worker thread keeps
  // one and lends it to whichever member it updates, so the buffers stay in cache and a member
  // holds only what must persist (networks, targets, optimiser state).
  struct LearnScratch {
    Net::Workspace actor;          // mu(s)
    Net::Workspace actor_target;   // mu'(s')
    Net::Workspace critic;         // Q([s; a]), then Q([s; mu(s)])
    Net::Workspace critic_target;  // Q'([s'; mu'(s')])
    Net::Workspace twin;           // the second critic's Q2([s; a]) (twin_critics only)
    Net::Workspace twin_target;    // Q2'([s'; mu'(s')])
    Vector actor_grads, critic_grads, twin_grads;
    Matrix q_grad;              // 1 x batch
    Matrix critic_input_grad;   // (state + action) x batch
    Matrix action_grad;         // action x batch
    Matrix targets;             // 1 x batch: y = r + gamma^k * (1 - terminal) * Q' (k steps)
    Matrix discounts;           // 1 x batch
    Net::Workspace actor_next;  // mu(s') (actor_smoothness only)
    Vector actor_next_grads;
    Matrix next_action_grad;  // action x batch
  };
  LearnScratch makeLearnScratch() const;

  // One critic step (eq. 4), one actor step (eq. 5) and the soft target updates (eq. 6) on a
  // minibatch drawn from this member's bootstrap subsample: stage() then learn() on one thread.
  // With the TD3 settings: both critics step, the actor every policy_delay-th time.
  UpdateStats update(const ReplayBuffer& replay, const BootstrapSampler& sampler, int member_index);

  // The two halves of update(), for updates that overlap with acting and with other members:
  // stage() draws the minibatch from the member's subsample and copies its records into staging
  // slot `slot` (the replay buffer may change afterwards), with the target policy noise, so that
  // every random draw happens on the caller's thread; learn() trains on that slot. Neither
  // allocates. learn() throws std::runtime_error, before changing any weight, when the TD loss
  // is not finite.
  void stage(const ReplayBuffer& replay, const BootstrapSampler& sampler, int member_index, int slot);
  // stage(), unless the minibatch draws a slot for which `pending(slot)` is true (a transition
  // not stored yet): then it returns false and leaves the member's generator as it was, so that
  // the next stage() draws the same minibatch.
  bool stageAvoiding(const ReplayBuffer& replay, const BootstrapSampler& sampler, int member_index, int slot,
                     const std::function<bool(Index)>& pending);
  UpdateStats learn(int slot, LearnScratch& scratch);
  static constexpr int kStagingSlots = 2;

  const DdpgConfig& config() const { return config_; }
  Net& actor() { return actor_; }
  Net& actorTarget() { return actor_target_; }
  // The policy act() drives (and actor files hold): the average when kept, else the actor.
  Net& policy() { return policy_average_ ? *policy_average_ : actor_; }
  const Net& policy() const { return policy_average_ ? *policy_average_ : actor_; }
  bool hasPolicyAverage() const { return policy_average_ != nullptr; }
  Net& critic() { return critic_; }
  Net& criticTarget() { return critic_target_; }
  const Net& actor() const { return actor_; }
  const Net& actorTarget() const { return actor_target_; }
  const Net& critic() const { return critic_; }
  const Net& criticTarget() const { return critic_target_; }
  Adam<Scalar>& actorOptimizer() { return actor_optimizer_; }
  Adam<Scalar>& criticOptimizer() { return critic_optimizer_; }
  const Adam<Scalar>& actorOptimizer() const { return actor_optimizer_; }
  const Adam<Scalar>& criticOptimizer() const { return critic_optimizer_; }
  // The second critic, its target and optimiser; only with twin_critics.
  bool hasTwin() const { return twin_ != nullptr; }
  Net& twinCritic() { return twin_->net; }
  Net& twinCriticTarget() { return twin_->target; }
  Adam<Scalar>& twinCriticOptimizer() { return twin_->optimizer; }
  const Net& twinCritic() const { return twin_->net; }
  const Net& twinCriticTarget() const { return twin_->target; }
  const Adam<Scalar>& twinCriticOptimizer() const { return twin_->optimizer; }
  // The generator that draws this member's minibatches.
  Rng& rng() { return rng_; }
  const Rng& rng() const { return rng_; }
  long updates() const { return critic_optimizer_.steps(); }

 private:
  void checkReplay(const ReplayBuffer& replay, const BootstrapSampler& sampler) const;
  void copyMinibatch(const ReplayBuffer& replay, int slot);
  void unpackMinibatch(const Matrix& records, LearnScratch& x);
  void criticStep(int slot, UpdateStats& stats, LearnScratch& x);
  void actorStep(UpdateStats& stats, LearnScratch& x);
  void smoothnessGradient(LearnScratch& x);

  struct Critic {
    Net net, target;
    Adam<Scalar> optimizer;
  };

  DdpgConfig config_;
  Rng rng_;
  Net actor_, actor_target_, critic_, critic_target_;
  Adam<Scalar> actor_optimizer_, critic_optimizer_;
  std::unique_ptr<Critic> twin_;
  std::unique_ptr<Net> policy_average_;  // policy_average_rate > 0 only

  Net::Workspace act_ws_;  // batch of one, for acting
  std::vector<Index> slots_;
  std::vector<Matrix> staged_;                 // kStagingSlots minibatches of raw replay records, one per column
  std::vector<Matrix> staged_noise_;           // their target policy noise, action x batch (target_noise > 0)
  std::unique_ptr<LearnScratch> own_scratch_;  // for update(), made on first use
};

}  // namespace bamddpg
