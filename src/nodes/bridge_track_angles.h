// A policy reads its track sensor k as the edge along angle k of the angles it trained with; a
// bridge that asked the server for other angles would feed it another observation without a
// sign of it. The nodes that drive a bridge's car check its angles against their policy's.
#pragma once

#include <ros/ros.h>

#include "bamddpg/envs/torcs/torcs_task.h"

namespace bamddpg {
namespace nodes {

// Throws ParamError when the bridge under `env_nh` (its `torcs_bridge/track_angles` parameter)
// asks for other angles than `task` observes; warns once when the parameter is not there (a
// bridge the package did not launch).
void requireBridgeTrackAngles(const ros::NodeHandle& env_nh, const TorcsTaskConfig& task);

}  // namespace nodes
}  // namespace bamddpg
