#include "arm_learning_params.h"

namespace bamddpg {
namespace nodes {

ArmExperimentConfig readArmExperiment(const ParamReader& params) {
  ArmExperimentConfig c = defaultArmExperiment();
  c.ensemble.members = params.positiveInt("members");
  c.ensemble.threads = params.nonNegativeInt("threads");
  c.ensemble.seed = static_cast<uint64_t>(params.nonNegativeInt("seed"));
  DdpgConfig& m = c.ensemble.member;
  m.actor_hidden = params.layerSizes("actor_hidden");
  m.critic_hidden = params.layerSizes("critic_hidden");
  m.actor_optimizer.learning_rate = params.positive("actor_learning_rate");
  m.critic_optimizer.learning_rate = params.positive("critic_learning_rate");
  m.gamma = params.inRange("gamma", 0.0, 1.0);
  m.tau = params.get<double>("tau", [](const double& v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
  m.batch_size = params.positiveInt("batch_size");
  c.replay.capacity = params.positiveInt("replay_capacity");
  c.replay.subsample_ratio =
      params.get<double>("subsample_ratio", [](const double& v) { return v > 0.0 && v <= 1.0; }, "in (0, 1] (m/n)");
  c.train.episodes = params.nonNegativeInt("episodes");
  c.train.seed = c.ensemble.seed;
  c.train.warmup_transitions = params.positiveInt("warmup_transitions");
  OuParams noise;
  noise.theta = params.get<double>("noise_theta", [](const double& v) { return v >= 0.0; }, ">= 0");
  noise.sigma = params.get<double>("noise_sigma", [](const double& v) { return v >= 0.0; }, ">= 0");
  noise.dt = params.positive("noise_dt");
  c.train.noise = {noise};
  c.train.noise_decay = params.get<double>("noise_decay", [](const double& v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
  c.train.min_noise_scale = params.inRange("min_noise_scale", 0.0, 1.0);
  c.eval_episodes = params.nonNegativeInt("eval_episodes");  // 0: no evaluation after training
  c.eval_seed = static_cast<uint64_t>(params.nonNegativeInt("eval_seed"));
  if (c.replay.capacity < m.batch_size) {
    throw ParamError("parameter replay_capacity (" + std::to_string(c.replay.capacity) +
                     ") must be at least batch_size (" + std::to_string(m.batch_size) + ")");
  }
  return c;
}

}  // namespace nodes
}  // namespace bamddpg
