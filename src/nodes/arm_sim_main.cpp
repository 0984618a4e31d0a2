#include "arm_sim.h"
#include "param_reader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "arm_sim");
  return bamddpg::nodes::runNode("arm_sim", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    bamddpg::nodes::ArmSimNode node(nh, private_nh);
    ros::spin();
    return 0;
  });
}
