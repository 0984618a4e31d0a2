// torcs_bridge_node's work inside the trainer's own process (trainer_node's bridges_in_trainer,
// train_torcs.launch bridges_in_trainer:=true): a TorcsBridge per environment, each reading its
// parameters where its node would (envK/torcs_bridge: torcs_env.launch node:=false loads them)
// and driving its link on a thread of its own. Commands and steps then pass between the
// environments and the bridges within the process: roscpp hands a message to a subscriber of the
// same process in the publishing thread, with no socket and no network thread to wake on either
// side. The price: a bridge that fails takes the trainer with it (separate nodes keep them apart).
#pragma once

#include <ros/ros.h>

#include <memory>
#include <thread>
#include <vector>

#include "torcs_bridge.h"

namespace bamddpg {
namespace nodes {

class HostedBridges {
 public:
  // Throws ParamError for a missing or invalid bridge parameter.
  HostedBridges(ros::NodeHandle& nh, int envs);
  // Stops every link (their races end) and waits for their threads.
  ~HostedBridges();
  HostedBridges(const HostedBridges&) = delete;
  HostedBridges& operator=(const HostedBridges&) = delete;

 private:
  std::vector<std::unique_ptr<TorcsBridge>> bridges_;
  std::vector<std::thread> threads_;
};

}  // namespace nodes
}  // namespace bamddpg
