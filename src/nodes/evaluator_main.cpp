// evaluator_node: runs a checkpoint's subpolicies and their aggregate on the same episodes of the
// arm simulator in env0/, without noise, prints the Table 1 comparison and writes it as JSON.
#include <fstream>

#include "bamddpg/envs/arm_task.h"
#include "bamddpg/train.h"
#include "param_reader.h"
#include "policy_loader.h"
#include "ros_arm_environment.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "evaluator");
  return bamddpg::nodes::runNode("evaluator", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    using namespace bamddpg;
    const nodes::ParamReader params(private_nh);
    const std::string checkpoint = params.get<std::string>("checkpoint");
    const int episodes = params.positiveInt("eval_episodes");
    const auto seed = static_cast<uint64_t>(params.nonNegativeInt("eval_seed"));
    const double timeout = params.positive("step_timeout");
    const std::string output = params.get<std::string>("output_dir");

    const std::unique_ptr<Ensemble> policy = nodes::loadPolicy(checkpoint, ArmTask::kStateSize, ArmTask::kActionSize, "the arm");
    Ensemble& ensemble = *policy;
    nodes::RosArmEnvironment env(nh, "env0", 0, timeout, false);
    ros::AsyncSpinner spinner(1);
    spinner.start();
    const std::vector<PolicyScore> scores = evaluatePolicies(ensemble, env, episodes, seed);
    const std::string table = scoresMarkdown(scores);
    ROS_INFO("evaluator: %s, %d episodes (same goals and start angles for every policy, no noise):\n%s",
             checkpoint.c_str(), episodes, table.c_str());
    if (!output.empty()) {
      std::ofstream(output + "/eval_table1.md") << table;
      std::ofstream(output + "/eval_table1.json") << scoresJson(scores);
    }
    return 0;
  });
}
