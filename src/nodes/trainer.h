// trainer_node: the ensemble and the replay buffer, trained over ROS on one or more arm_sim_nodes
// (namespaces env0, env1, ...), with Algorithm 1's two modes: one environment, members take turns;
// several, member k bound to env k.
#pragma once

#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <condition_variable>
#include <fstream>
#include <memory>
#include <mutex>
#include <vector>

#include "bamddpg/arm_experiment.h"
#include "ros_arm_environment.h"

namespace bamddpg {
namespace nodes {

class TrainerNode {
 public:
  // Throws ParamError naming a missing or invalid parameter.
  TrainerNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  // Trains, saves, evaluates; returns the process exit code.
  int run();

 private:
  void onEpisode(const EpisodeRecord& record);
  bool onSave(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response);
  void serveSaveRequest();
  void save(const std::string& why);
  void waitForRecorder();

  ArmExperimentConfig config_;
  std::string output_dir_;
  int checkpoint_every_ = 0;
  std::unique_ptr<Ensemble> ensemble_;
  std::unique_ptr<CentralReplay> replay_;
  std::vector<std::unique_ptr<RosArmEnvironment>> environments_;

  ros::Publisher episode_pub_;
  ros::ServiceServer save_srv_;
  std::ofstream curve_;
  ros::WallTime started_;
  double dt_ = 0.1;
  bool wait_for_recorder_ = false;

  // The save service asks; the training thread saves between two steps.
  std::mutex save_mutex_;
  std::condition_variable saved_;
  bool save_requested_ = false;
  bool save_done_ = false;
  bool training_ = false;
  std::string save_message_;
};

}  // namespace nodes
}  // namespace bamddpg
