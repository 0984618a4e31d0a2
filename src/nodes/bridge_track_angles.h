// A policy reads its track sensor k as the edge along angle k of the angles it trained with; a
// bridge that asked the server for other angles would feed it another observation without a
// sign of it. The nodes that drive a bridge's car check its angles against their policy's, and a
// bridge given the checkpoint it serves asks for the angles that checkpoint's policy stores.
#pragma once

#include <ros/ros.h>

#include <string>
#include <vector>

#include "bamddpg/envs/torcs/torcs_task.h"

namespace bamddpg {
namespace nodes {

// The angles a bridge asks the server for: the track_angles of the policy stored in the actors
// file `policy_checkpoint`, when it names one that stores a policy; otherwise `configured` (its
// track_angles parameter). Throws CheckpointError or SettingsError naming the file.
std::vector<double> bridgeTrackAngles(const std::vector<double>& configured, const std::string& policy_checkpoint);

// Throws ParamError when the bridge under `env_nh` (its `torcs_bridge/track_angles` parameter,
// or the angles its `torcs_bridge/policy_checkpoint` stores) asks for other angles than `task`
// observes; warns once when the parameter is not there (a bridge the package did not launch).
void requireBridgeTrackAngles(const ros::NodeHandle& env_nh, const TorcsTaskConfig& task);

}  // namespace nodes
}  // namespace bamddpg
