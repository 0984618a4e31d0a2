#include "inference.h"
#include "param_reader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "inference");
  return bamddpg::nodes::runNode("inference", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    bamddpg::nodes::InferenceNode node(nh, private_nh);
    ros::spin();
    return 0;
  });
}
