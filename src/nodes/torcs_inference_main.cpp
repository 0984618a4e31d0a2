#include "param_reader.h"
#include "torcs_inference.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "torcs_inference");
  return bamddpg::nodes::runNode("torcs_inference", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    bamddpg::nodes::TorcsInferenceNode node(nh, private_nh);
    ros::spin();
    return node.gaveUp() ? 1 : 0;
  });
}
