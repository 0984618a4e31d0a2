#include "bamddpg/learning/ddpg_member.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace bamddpg {

MlpShape DdpgConfig::actorShape() const {
  MlpShape shape;
  shape.layer_sizes.push_back(state_size);
  shape.layer_sizes.insert(shape.layer_sizes.end(), actor_hidden.begin(), actor_hidden.end());
  shape.layer_sizes.push_back(action_size);
  shape.output_activation = actor_output;
  return shape;
}

MlpShape DdpgConfig::criticShape() const {
  MlpShape shape;
  shape.layer_sizes.push_back(state_size + action_size);
  shape.layer_sizes.insert(shape.layer_sizes.end(), critic_hidden.begin(), critic_hidden.end());
  shape.layer_sizes.push_back(1);
  shape.output_activation = Activation::kLinear;
  return shape;
}

void DdpgConfig::validate() const {
  auto fail = [](const std::string& message) { throw std::invalid_argument("ddpg: " + message); };
  if (state_size < 1) fail("state_size " + std::to_string(state_size) + " is below 1");
  if (action_size < 1) fail("action_size " + std::to_string(action_size) + " is below 1");
  if (!(gamma >= 0.0 && gamma <= 1.0)) fail("gamma " + std::to_string(gamma) + " is outside [0, 1]");
  if (!(tau > 0.0 && tau <= 1.0)) fail("tau " + std::to_string(tau) + " is outside (0, 1]");
  if (batch_size < 1) fail("batch_size " + std::to_string(batch_size) + " is below 1");
  if (!(actor_smoothness >= 0.0 && std::isfinite(actor_smoothness))) {
    fail("actor_smoothness " + std::to_string(actor_smoothness) + " is not a finite value >= 0");
  }
  if (!(actor_preactivation_penalty >= 0.0 && std::isfinite(actor_preactivation_penalty))) {
    fail("actor_preactivation_penalty " + std::to_string(actor_preactivation_penalty) + " is not a finite value >= 0");
  }
  if (!(target_noise >= 0.0 && std::isfinite(target_noise))) {
    fail("target_noise " + std::to_string(target_noise) + " is not a finite value >= 0");
  }
  if (!(target_noise_clip >= 0.0 && std::isfinite(target_noise_clip))) {
    fail("target_noise_clip " + std::to_string(target_noise_clip) + " is not a finite value >= 0");
  }
  if (policy_delay < 1) fail("policy_delay " + std::to_string(policy_delay) + " is below 1");
  if (!(policy_average_rate >= 0.0 && policy_average_rate <= 1.0)) {
    fail("policy_average_rate " + std::to_string(policy_average_rate) + " is outside [0, 1] (0: no average)");
  }
  actorShape().validate("ddpg: actor");
  criticShape().validate("ddpg: critic");
  actor_optimizer.validate("ddpg: actor_optimizer");
  critic_optimizer.validate("ddpg: critic_optimizer");
}

namespace {
DdpgMember::Net makeInitialised(const MlpShape& shape, Rng& rng) {
  DdpgMember::Net net(shape);
  net.initialize(rng);
  return net;
}
}  // namespace

DdpgMember::DdpgMember(const DdpgConfig& config, uint64_t seed)
    : config_((config.validate(), config)),
      rng_(seed),
      actor_(makeInitialised(config_.actorShape(), rng_)),
      actor_target_(actor_),
      critic_(makeInitialised(config_.criticShape(), rng_)),
      critic_target_(critic_),
      actor_optimizer_(actor_.numParams(), config_.actor_optimizer),
      critic_optimizer_(critic_.numParams(), config_.critic_optimizer),
      act_ws_(actor_.makeWorkspace(1)),
      slots_(static_cast<size_t>(config_.batch_size)),
      staged_(kStagingSlots, Matrix::Zero(2 * config_.state_size + config_.action_size + 2, config_.batch_size)),
      staged_noise_(kStagingSlots, Matrix::Zero(config_.action_size, config_.batch_size)) {
  // Drawn after the first pair's weights: the actor and the first critic start the same with or
  // without a twin.
  if (config_.twin_critics) {
    Net twin = makeInitialised(config_.criticShape(), rng_);
    Net target = twin;
    twin_ = std::make_unique<Critic>(
        Critic{std::move(twin), std::move(target), Adam<Scalar>(critic_.numParams(), config_.critic_optimizer)});
  }
  if (config_.policy_average_rate > 0.0) policy_average_ = std::make_unique<Net>(actor_);
}

namespace {
void actWith(DdpgMember::Net& net, DdpgMember::Net::Workspace& ws, const Scalar* state, Scalar* action) {
  ws.input() = Eigen::Map<const Matrix>(state, ws.input().rows(), 1);
  net.forward(ws);
  Eigen::Map<Matrix>(action, ws.output().rows(), 1) = ws.output();
}
}  // namespace

void DdpgMember::act(const Scalar* state, Scalar* action) { actWith(policy(), act_ws_, state, action); }

void DdpgMember::actOnline(const Scalar* state, Scalar* action) { actWith(actor_, act_ws_, state, action); }

void DdpgMember::stage(const ReplayBuffer& replay, const BootstrapSampler& sampler, int member_index, int slot) {
  checkReplay(replay, sampler);
  sampler.sample(member_index, rng_, config_.batch_size, slots_.data());
  copyMinibatch(replay, slot);
}

bool DdpgMember::stageAvoiding(const ReplayBuffer& replay, const BootstrapSampler& sampler, int member_index, int slot,
                               const std::function<bool(Index)>& pending) {
  checkReplay(replay, sampler);
  const Rng before = rng_;
  sampler.sample(member_index, rng_, config_.batch_size, slots_.data());
  if (std::any_of(slots_.begin(), slots_.end(), pending)) {
    rng_ = before;
    return false;
  }
  copyMinibatch(replay, slot);
  return true;
}

void DdpgMember::checkReplay(const ReplayBuffer& replay, const BootstrapSampler& sampler) const {
  if (replay.stateSize() != config_.state_size || replay.actionSize() != config_.action_size) {
    throw std::invalid_argument("ddpg: replay buffer sizes do not match the member's networks");
  }
  if (sampler.stored() == 0) throw std::logic_error("ddpg: update called on an empty replay buffer");
}

// Copies the drawn slots' records into staging slot `slot` and draws their target policy noise.
void DdpgMember::copyMinibatch(const ReplayBuffer& replay, int slot) {
  // Ask for every record's cache lines before copying any: the misses of a large buffer then
  // overlap instead of arriving one record at a time.
  const Index record_bytes = replay.recordSize() * static_cast<Index>(sizeof(Scalar));
  for (int j = 0; j < config_.batch_size; ++j) {
    const char* record = reinterpret_cast<const char*>(replay.state(slots_[static_cast<size_t>(j)]));
    for (Index offset = 0; offset < record_bytes; offset += 64) __builtin_prefetch(record + offset);
    __builtin_prefetch(record + record_bytes - 1);  // a record straddles one more line than it fills
  }
  Matrix& records = staged_[static_cast<size_t>(slot)];
  for (int j = 0; j < config_.batch_size; ++j) {
    const Scalar* record = replay.state(slots_[static_cast<size_t>(j)]);
    std::copy(record, record + replay.recordSize(), records.col(j).data());
  }
  if (config_.target_noise > 0.0) {
    std::normal_distribution<double> normal(0.0, config_.target_noise);
    Matrix& noise = staged_noise_[static_cast<size_t>(slot)];
    for (Index j = 0; j < noise.cols(); ++j) {
      for (Index d = 0; d < noise.rows(); ++d) {
        noise(d, j) =
            static_cast<Scalar>(std::clamp(normal(rng_), -config_.target_noise_clip, config_.target_noise_clip));
      }
    }
  }
}

// Spreads the staged records [s | a | r | s' | end] over the networks' input buffers; a record of
// k steps bootstraps with gamma^k (end: k, or -k when terminal).
void DdpgMember::unpackMinibatch(const Matrix& records, LearnScratch& x) {
  const int s = config_.state_size;
  const int a = config_.action_size;
  const Scalar gamma = static_cast<Scalar>(config_.gamma);
  x.critic.input().topRows(s + a) = records.topRows(s + a);
  x.targets = records.row(s + a);
  x.actor_target.input() = records.middleRows(s + a + 1, s);
  x.critic_target.input().topRows(s) = records.middleRows(s + a + 1, s);
  for (int j = 0; j < config_.batch_size; ++j) {
    const Scalar end = records(2 * s + a + 1, j);
    const Scalar steps = ReplayBuffer::endSteps(end);
    if (config_.terminal_masking && ReplayBuffer::endIsTerminal(end)) {
      x.discounts(0, j) = Scalar(0);
    } else {
      x.discounts(0, j) = steps == Scalar(1) ? gamma : static_cast<Scalar>(std::pow(config_.gamma, steps));
    }
  }
}

void DdpgMember::criticStep(int slot, UpdateStats& stats, LearnScratch& x) {
  const int a = config_.action_size;
  const Scalar batch = static_cast<Scalar>(config_.batch_size);
  actor_target_.forward(x.actor_target);
  auto next_action = x.critic_target.input().bottomRows(a);
  next_action = x.actor_target.output();
  if (config_.target_noise > 0.0) {
    next_action += staged_noise_[static_cast<size_t>(slot)];
    if (config_.actor_output == Activation::kTanh) next_action = next_action.cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
  }
  critic_target_.forward(x.critic_target);
  if (twin_) {
    x.twin_target.input() = x.critic_target.input();
    twin_->target.forward(x.twin_target);
    x.targets.array() += x.discounts.array() * x.critic_target.output().array().min(x.twin_target.output().array());
  } else {
    x.targets.array() += x.discounts.array() * x.critic_target.output().array();
  }

  critic_.forward(x.critic);
  x.q_grad = x.critic.output() - x.targets;  // TD error
  stats.critic_loss = static_cast<double>(x.q_grad.squaredNorm()) / config_.batch_size;
  stats.mean_q = static_cast<double>(x.critic.output().mean());
  double twin_loss = 0.0;
  if (twin_) {
    x.twin.input() = x.critic.input();
    twin_->net.forward(x.twin);
    twin_loss = static_cast<double>((x.twin.output() - x.targets).squaredNorm()) / config_.batch_size;
  }
  // Both losses are checked before either critic changes.
  if (!std::isfinite(stats.critic_loss) || !std::isfinite(twin_loss)) {
    throw std::runtime_error("ddpg: the critic's TD loss is " + std::to_string(stats.critic_loss + twin_loss) +
                             " after " + std::to_string(updates()) + " updates (diverged: lower the learning rates)");
  }
  x.q_grad *= Scalar(2) / batch;  // d mean((Q - y)^2) / dQ
  critic_.backward(x.q_grad, x.critic, &x.critic_grads, nullptr);
  // The critic target's soft update (eq. 6) rides along: the actor step below does not read it.
  critic_optimizer_.step(critic_.params(), x.critic_grads, critic_target_.params(), static_cast<Scalar>(config_.tau));
  if (twin_) {
    x.q_grad = (x.twin.output() - x.targets) * (Scalar(2) / batch);
    twin_->net.backward(x.q_grad, x.twin, &x.twin_grads, nullptr);
    twin_->optimizer.step(twin_->net.params(), x.twin_grads, twin_->target.params(), static_cast<Scalar>(config_.tau));
  }
}

void UpdateTotals::add(const UpdateStats& s) {
  critic_loss += s.critic_loss;
  mean_q += s.mean_q;
  ++critic_steps;
  if (s.actor_stepped) {
    actor_q += s.actor_q;
    ++actor_steps;
  }
}

void UpdateTotals::add(const UpdateTotals& t) {
  critic_loss += t.critic_loss;
  mean_q += t.mean_q;
  actor_q += t.actor_q;
  critic_steps += t.critic_steps;
  actor_steps += t.actor_steps;
}

void DdpgMember::actorStep(UpdateStats& stats, LearnScratch& x) {
  const int s = config_.state_size;
  const int a = config_.action_size;
  // The states are already in the critic's input: reuse them for the actor, then put mu(s)
  // where the replayed actions were.
  x.actor.input() = x.critic.input().topRows(s);
  actor_.forward(x.actor);
  x.critic.input().bottomRows(a) = x.actor.output();
  critic_.forward(x.critic);
  stats.actor_stepped = true;
  stats.actor_q = static_cast<double>(x.critic.output().mean());
  x.q_grad.setConstant(Scalar(-1) / static_cast<Scalar>(config_.batch_size));  // maximise mean Q
  critic_.backward(x.q_grad, x.critic, nullptr, &x.critic_input_grad);
  x.action_grad = x.critic_input_grad.bottomRows(a);
  if (config_.actor_smoothness > 0.0) smoothnessGradient(x);
  actor_.backward(x.action_grad, x.actor, &x.actor_grads, nullptr,
                  static_cast<Scalar>(config_.actor_preactivation_penalty));
  if (config_.actor_smoothness > 0.0) x.actor_grads += x.actor_next_grads;
  actor_optimizer_.step(actor_.params(), x.actor_grads, actor_target_.params(), static_cast<Scalar>(config_.tau));
  if (policy_average_) {
    const auto rate = static_cast<Scalar>(config_.policy_average_rate);
    policy_average_->params() += rate * (actor_.params() - policy_average_->params());
  }
}

// The gradient of lambda * mean |mu(s) - mu(s')|^2: into dLoss/dmu(s) for the pass on s, and
// through a pass of the same actor on s' into actor_next_grads.
void DdpgMember::smoothnessGradient(LearnScratch& x) {
  x.actor_next.input() = x.actor_target.input();  // s', the target actor's input
  actor_.forward(x.actor_next);
  const Scalar weight = static_cast<Scalar>(2.0 * config_.actor_smoothness / config_.batch_size);
  x.next_action_grad = weight * (x.actor_next.output() - x.actor.output());
  x.action_grad -= x.next_action_grad;
  actor_.backward(x.next_action_grad, x.actor_next, &x.actor_next_grads, nullptr);
}

DdpgMember::LearnScratch DdpgMember::makeLearnScratch() const {
  const int b = config_.batch_size;
  const bool smooth = config_.actor_smoothness > 0.0;
  LearnScratch x{actor_.makeWorkspace(b),
                 actor_.makeWorkspace(b),
                 critic_.makeWorkspace(b),
                 critic_.makeWorkspace(b),
                 twin_ ? critic_.makeWorkspace(b) : Net::Workspace{},
                 twin_ ? critic_.makeWorkspace(b) : Net::Workspace{},
                 Vector::Zero(actor_.numParams()),
                 Vector::Zero(critic_.numParams()),
                 Vector::Zero(twin_ ? critic_.numParams() : 0),
                 Matrix::Zero(1, b),
                 Matrix::Zero(config_.state_size + config_.action_size, b),
                 Matrix::Zero(config_.action_size, b),
                 Matrix::Zero(1, b),
                 Matrix::Zero(1, b),
                 smooth ? actor_.makeWorkspace(b) : Net::Workspace{},
                 Vector::Zero(smooth ? actor_.numParams() : 0),
                 Matrix::Zero(config_.action_size, smooth ? b : 0)};
  return x;
}

UpdateStats DdpgMember::learn(int slot, LearnScratch& scratch) {
  unpackMinibatch(staged_[static_cast<size_t>(slot)], scratch);
  UpdateStats stats;
  criticStep(slot, stats, scratch);
  if (updates() % config_.policy_delay == 0) actorStep(stats, scratch);
  return stats;
}

UpdateStats DdpgMember::update(const ReplayBuffer& replay, const BootstrapSampler& sampler, int member_index) {
  if (!own_scratch_) own_scratch_ = std::make_unique<LearnScratch>(makeLearnScratch());
  stage(replay, sampler, member_index, 0);
  return learn(0, *own_scratch_);
}

}  // namespace bamddpg
