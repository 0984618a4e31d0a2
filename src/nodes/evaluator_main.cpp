// evaluator_node: runs a checkpoint's subpolicies and their aggregate without noise and prints
// the paper's comparison. task arm: the same episodes of the arm simulator in env0/ (Table 1);
// task torcs: eval_steps steps (or eval_laps laps) of each of eval_tracks through the bridge in
// env0/ (Tables 4 and 6).

#include "bamddpg/envs/arm/arm_task.h"
#include "bamddpg/learning/train.h"
#include "bamddpg/util/text_file.h"
#include "param_reader.h"
#include "policy_loader.h"
#include "ros_arm_environment.h"
#include "torcs_trainer_setup.h"

namespace {

using namespace bamddpg;

int evaluateArm(ros::NodeHandle& nh, const nodes::ParamReader& params, const std::string& checkpoint,
                const std::string& output) {
  const int episodes = params.positiveInt("eval_episodes");
  const auto seed = static_cast<uint64_t>(params.nonNegativeInt("eval_seed"));
  const double timeout = params.positive("step_timeout");
  const std::unique_ptr<Ensemble> ensemble =
      nodes::loadPolicy(checkpoint, ArmTask::kStateSize, ArmTask::kActionSize, "the arm");
  nodes::RosArmEnvironment env(nh, "env0", 0, timeout, false, 0.1);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::vector<PolicyScore> scores = evaluatePolicies(*ensemble, env, episodes, seed);
  const std::string table = scoresMarkdown(scores);
  ROS_INFO("evaluator: %s, %d episodes (same goals and start angles for every policy, no noise):\n%s",
           checkpoint.c_str(), episodes, table.c_str());
  if (!output.empty()) {
    writeTextFile(output + "/eval_table1.md", table);
    writeTextFile(output + "/eval_table1.json", scoresJson(scores));
  }
  return 0;
}

int evaluateTorcs(ros::NodeHandle& nh, const nodes::ParamReader& params, const std::string& checkpoint,
                  const std::string& output) {
  const TorcsTaskConfig task = nodes::torcsDrivingTask(checkpoint, readTorcsTask(params), "evaluator");
  const auto tracks = params.get<std::vector<std::string>>(
      "eval_tracks", [](const std::vector<std::string>& v) { return !v.empty(); }, "a non-empty list of tracks");
  const double timeout = params.positive("step_timeout");
  const int steps = params.positiveInt("eval_steps");
  const int laps = params.nonNegativeInt("eval_laps");
  const std::unique_ptr<Ensemble> ensemble =
      nodes::loadPolicy(checkpoint, task.stateSize(), kTorcsActionSize, "the TORCS task");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const std::string table = nodes::evaluateTorcsDrives(*ensemble, nh, task, tracks, timeout, output, steps, laps);
  const std::string in_laps = laps > 0 ? " or " + std::to_string(laps) + " laps" : "";
  ROS_INFO("evaluator: %s, %d steps%s per policy and track (no noise), Tables 4 and 6:\n%s", checkpoint.c_str(), steps,
           in_laps.c_str(), table.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "evaluator");
  return bamddpg::nodes::runNode("evaluator", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    const bamddpg::nodes::ParamReader params(private_nh);
    const std::string task = params.get<std::string>(
        "task", [](const std::string& v) { return v == "arm" || v == "torcs"; }, "arm or torcs");
    const std::string checkpoint = params.get<std::string>("checkpoint");
    const std::string output = params.get<std::string>("output_dir");
    return task == "arm" ? evaluateArm(nh, params, checkpoint, output) : evaluateTorcs(nh, params, checkpoint, output);
  });
}
