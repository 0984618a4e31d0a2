#include "bamddpg/run/arm_experiment.h"

namespace bamddpg {

ArmExperimentConfig defaultArmExperiment() {
  ArmExperimentConfig c;
  c.ensemble.members = 3;
  c.ensemble.member.state_size = ArmTask::kStateSize;
  c.ensemble.member.action_size = ArmTask::kActionSize;
  c.ensemble.member.actor_hidden = {128, 128};
  c.ensemble.member.critic_hidden = {128, 128};
  c.ensemble.member.actor_output = Activation::kTanh;
  c.ensemble.member.actor_optimizer.learning_rate = 1e-3;
  c.ensemble.member.critic_optimizer.learning_rate = 1e-3;
  c.ensemble.member.gamma = 0.95;
  c.ensemble.member.tau = 0.01;
  c.ensemble.member.batch_size = 64;
  c.replay.capacity = 50000;
  c.replay.subsample_ratio = 0.5;
  c.train.episodes = 500;
  c.train.warmup_transitions = 1000;
  OuParams noise;
  noise.theta = 0.15;
  noise.sigma = 0.3;
  noise.dt = 1.0;
  c.train.noise = {noise};
  c.train.noise_decay = 0.99;
  c.train.min_noise_scale = 0.1;
  return c;
}

}  // namespace bamddpg
