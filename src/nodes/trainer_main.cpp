#include "param_reader.h"
#include "trainer.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "trainer");
  return bamddpg::nodes::runNode("trainer", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    bamddpg::nodes::TrainerNode node(nh, private_nh);
    return node.run();
  });
}
