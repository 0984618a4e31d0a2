#include "policy_loader.h"

#include <ros/console.h>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/checkpoint_policy.h"

namespace bamddpg {
namespace nodes {

std::unique_ptr<Ensemble> loadPolicy(const std::string& path, int state_size, int action_size,
                                     const std::string& task) {
  const CheckpointInfo info = inspectCheckpoint(path);
  if (info.state_size != state_size || info.action_size != action_size) {
    throw CheckpointError("checkpoint " + path + " was trained for state " + std::to_string(info.state_size) +
                          " / action " + std::to_string(info.action_size) + ", but " + task + " has state " +
                          std::to_string(state_size) + " / action " + std::to_string(action_size));
  }
  EnsembleConfig config = ensembleConfigFor(info);
  config.threads = 1;
  auto ensemble = std::make_unique<Ensemble>(config);
  loadCheckpoint(path, *ensemble);
  return ensemble;
}

TorcsTaskConfig torcsDrivingTask(const std::string& path, const TorcsTaskConfig& configured, const std::string& node) {
  // Information, not a warning: the parameters always hold a policy (torcs_policy.yaml's), and a
  // shipped racing policy overrides its gearbox by design.
  const DrivingPolicy policy = drivingPolicy(path, inspectCheckpoint(path), configured);
  ROS_INFO("%s: %s", node.c_str(), describeDrivingPolicy(path, policy).c_str());
  return policy.task;
}

}  // namespace nodes
}  // namespace bamddpg
