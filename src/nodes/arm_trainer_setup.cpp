// trainer_node on the arm: its environments over arm_sim_node, the validation and Table 1.
#include "bamddpg/run/run_spec.h"
#include "bamddpg/util/text_file.h"
#include "ros_arm_environment.h"
#include "trainer.h"

namespace bamddpg {
namespace nodes {

TrainerSetup armTrainerSetup(const ParamReader& params, ros::NodeHandle& nh, const EnvironmentParams& envs) {
  const ArmRunSpec spec = readArmRunSpec(params);
  const ArmExperimentConfig& c = spec.experiment;
  const double dt = params.positive("env_dt");
  TrainerSetup setup;
  setup.learner = {c.ensemble, c.replay, c.train, {}};  // the arm's actors store no policy
  setup.plan = spec.plan;
  setup.settings = runSettings(spec);
  for (int k = 0; k < spec.plan.envs; ++k) {
    setup.environments.push_back(std::make_unique<RosArmEnvironment>(
        nh, "env" + std::to_string(k), k, envs.step_timeout_s, envs.publish_transitions, dt));
  }
  RosEnvironment* first = setup.environments.front().get();
  const int check_episodes = spec.check_episodes;
  // Validation episodes of their own, apart from the evaluation's.
  const uint64_t check_seed = c.eval_seed + 1;
  // One environment: nothing to go on to after a failure.
  setup.validate = [first, check_episodes, check_seed](Ensemble& ensemble, bool members, int /*failures_allowed*/) {
    return validateBySuccess(ensemble, *first, check_episodes, check_seed, members);
  };
  if (c.eval_episodes > 0) {
    setup.evaluate = [first, c](Ensemble& ensemble, const std::string& output_dir) {
      const std::vector<PolicyScore> scores = evaluatePolicies(ensemble, *first, c.eval_episodes, c.eval_seed);
      const std::string table = scoresMarkdown(scores);
      writeTextFile(output_dir + "/table1.md", table);
      writeTextFile(output_dir + "/table1.json", scoresJson(scores));
      return "Table 1 over " + std::to_string(c.eval_episodes) + " episodes:\n" + table;
    };
  }
  return setup;
}

}  // namespace nodes
}  // namespace bamddpg
