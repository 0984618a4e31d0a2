#include "bridge_track_angles.h"

#include <algorithm>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/checkpoint_policy.h"
#include "param_reader.h"

namespace bamddpg {
namespace nodes {

std::vector<double> bridgeTrackAngles(const std::vector<double>& configured, const std::string& policy_checkpoint) {
  if (policy_checkpoint.empty()) return configured;
  const CheckpointInfo info = inspectCheckpoint(policy_checkpoint);
  // A file that stores no policy drives with its driver's parameters, so the bridge keeps its own.
  if (info.policy.empty()) return configured;
  TorcsTaskConfig task;
  if (configured.size() == task.track_angles.size())
    std::copy(configured.begin(), configured.end(), task.track_angles.begin());
  const DrivingPolicy policy = drivingPolicy(policy_checkpoint, info, task);
  return std::vector<double>(policy.task.track_angles.begin(), policy.task.track_angles.end());
}

void requireBridgeTrackAngles(const ros::NodeHandle& env_nh, const TorcsTaskConfig& task) {
  const std::string key = "torcs_bridge/track_angles";
  const std::vector<double> policy(task.track_angles.begin(), task.track_angles.end());
  std::vector<double> bridge;
  if (!env_nh.getParam(key, bridge)) {
    ROS_WARN_ONCE("no parameter %s: the bridge's track sensor angles cannot be checked against the policy's %s",
                  env_nh.resolveName(key).c_str(), settingList(policy).c_str());
    return;
  }
  std::string checkpoint;
  env_nh.getParam("torcs_bridge/policy_checkpoint", checkpoint);
  const std::vector<double> asked = bridgeTrackAngles(bridge, checkpoint);
  if (asked != policy) {
    const std::string source = asked == bridge ? "parameter " + env_nh.resolveName(key) + " is "
                                               : "the bridge asks for the angles of " + checkpoint + ", ";
    throw ParamError(source + settingList(asked) + ", but the policy observes the track sensors along " +
                     settingList(policy) +
                     " (track_angles): launch the bridge with the policy's settings (torcs_env.launch settings:=) or "
                     "its checkpoint (policy_checkpoint:=)");
  }
}

}  // namespace nodes
}  // namespace bamddpg
