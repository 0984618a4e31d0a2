#include "learning_params.h"

#include <cmath>

namespace bamddpg {
namespace nodes {

namespace {
bool inUnitInterval(const double& v) { return v > 0.0 && v <= 1.0; }
}  // namespace

void readLearning(const ParamReader& params, EnsembleConfig& ensemble, ReplayConfig& replay, TrainConfig& train) {
  ensemble.members = params.positiveInt("members");
  ensemble.threads = params.nonNegativeInt("threads");
  ensemble.seed = static_cast<uint64_t>(params.nonNegativeInt("seed"));
  DdpgConfig& m = ensemble.member;
  m.actor_hidden = params.layerSizes("actor_hidden");
  m.critic_hidden = params.layerSizes("critic_hidden");
  m.actor_optimizer.learning_rate = params.positive("actor_learning_rate");
  m.critic_optimizer.learning_rate = params.positive("critic_learning_rate");
  m.gamma = params.inRange("gamma", 0.0, 1.0);
  m.tau = params.get<double>("tau", inUnitInterval, "in (0, 1]");
  m.batch_size = params.positiveInt("batch_size");
  auto finiteNonNegative = [](const double& v) { return v >= 0.0 && std::isfinite(v); };
  m.actor_preactivation_penalty = params.get<double>("actor_preactivation_penalty", finiteNonNegative, ">= 0");
  m.twin_critics = params.get<bool>("twin_critics");
  m.target_noise = params.get<double>("target_noise", finiteNonNegative, ">= 0");
  m.target_noise_clip = params.get<double>("target_noise_clip", finiteNonNegative, ">= 0");
  m.policy_delay = params.positiveInt("policy_delay");
  replay.capacity = params.positiveInt("replay_capacity");
  replay.subsample_ratio = params.get<double>("subsample_ratio", inUnitInterval, "in (0, 1] (m/n)");
  train.episodes = params.nonNegativeInt("episodes");
  train.seed = ensemble.seed;
  train.warmup_transitions = params.positiveInt("warmup_transitions");
  train.updates_per_step = params.positiveInt("updates_per_step");
  train.noise_decay = params.get<double>("noise_decay", inUnitInterval, "in (0, 1]");
  train.min_noise_scale = params.inRange("min_noise_scale", 0.0, 1.0);
  if (replay.capacity < m.batch_size) {
    throw ParamError("parameter replay_capacity (" + std::to_string(replay.capacity) +
                     ") must be at least batch_size (" + std::to_string(m.batch_size) + ")");
  }
}

}  // namespace nodes
}  // namespace bamddpg
