#include "bridge_track_angles.h"

#include <string>
#include <vector>

#include "param_reader.h"

namespace bamddpg {
namespace nodes {

void requireBridgeTrackAngles(const ros::NodeHandle& env_nh, const TorcsTaskConfig& task) {
  const std::string key = "torcs_bridge/track_angles";
  const std::vector<double> policy(task.track_angles.begin(), task.track_angles.end());
  std::vector<double> bridge;
  if (!env_nh.getParam(key, bridge)) {
    ROS_WARN_ONCE("no parameter %s: the bridge's track sensor angles cannot be checked against the policy's %s",
                  env_nh.resolveName(key).c_str(), settingList(policy).c_str());
    return;
  }
  if (bridge != policy) {
    throw ParamError("parameter " + env_nh.resolveName(key) + " is " + settingList(bridge) +
                     ", but the policy observes the track sensors along " + settingList(policy) +
                     " (track_angles): launch the bridge with the policy's settings (torcs_env.launch settings:=)");
  }
}

}  // namespace nodes
}  // namespace bamddpg
