#include "hosted_bridges.h"

#include <exception>
#include <string>

namespace bamddpg {
namespace nodes {

HostedBridges::HostedBridges(ros::NodeHandle& nh, int envs) {
  for (int k = 0; k < envs; ++k) {
    const std::string ns = "env" + std::to_string(k);
    ros::NodeHandle bridge_nh(nh, ns);
    ros::NodeHandle bridge_private(nh, ns + "/torcs_bridge");
    bridges_.push_back(std::make_unique<TorcsBridge>(bridge_nh, bridge_private));
  }
  for (const std::unique_ptr<TorcsBridge>& bridge : bridges_) {
    TorcsBridge* driven = bridge.get();
    threads_.emplace_back([driven] {
      try {
        driven->run(false);  // the trainer's spinner serves the bridge's timers
      } catch (const std::exception& e) {
        ROS_FATAL("torcs_bridge (in the trainer): %s; shutting down", e.what());
        ros::requestShutdown();
      }
    });
  }
}

HostedBridges::~HostedBridges() {
  for (const std::unique_ptr<TorcsBridge>& bridge : bridges_) bridge->stop();
  for (std::thread& thread : threads_) thread.join();
}

}  // namespace nodes
}  // namespace bamddpg
