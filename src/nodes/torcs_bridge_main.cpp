#include "torcs_bridge.h"

#include "param_reader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "torcs_bridge");
  return bamddpg::nodes::runNode("torcs_bridge", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    bamddpg::nodes::TorcsBridge bridge(nh, private_nh);
    return bridge.run();
  });
}
