#include "arm_learning_params.h"

#include <fstream>

#include "ros_arm_environment.h"
#include "trainer.h"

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

TrainerSetup armTrainerSetup(const ParamReader& params, ros::NodeHandle& nh, const EnvironmentParams& envs) {
  const ArmExperimentConfig c = readArmExperiment(params);
  const double dt = params.positive("env_dt");
  TrainerSetup setup;
  setup.ensemble = c.ensemble;
  setup.replay = c.replay;
  setup.train = c.train;
  for (int k = 0; k < envs.count; ++k) {
    setup.environments.push_back(std::make_unique<RosArmEnvironment>(nh, "env" + std::to_string(k), k,
                                                                     envs.step_timeout_s, envs.publish_transitions, dt));
  }
  if (c.eval_episodes > 0) {
    RosEnvironment* first = setup.environments.front().get();
    setup.evaluate = [first, c](Ensemble& ensemble, const std::string& output_dir) {
      const std::vector<PolicyScore> scores = evaluatePolicies(ensemble, *first, c.eval_episodes, c.eval_seed);
      const std::string table = scoresMarkdown(scores);
      std::ofstream(output_dir + "/table1.md") << table;
      std::ofstream(output_dir + "/table1.json") << scoresJson(scores);
      return "Table 1 over " + std::to_string(c.eval_episodes) + " episodes:\n" + table;
    };
  }
  return setup;
}

}  // namespace nodes
}  // namespace bamddpg
