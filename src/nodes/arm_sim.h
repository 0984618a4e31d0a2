// arm_sim_node: the 2D arm task behind ROS topics.
//
// Lockstep mode (training): every command that answers the current observation steps the task
// once and publishes the next observation, so training runs as fast as the trainer answers; with
// /use_sim_time the node also publishes /clock, advanced by dt per step. Real-time mode (for
// watching): the task steps at 1/dt Hz with the newest command and starts a new episode by itself.
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>

#include "answer_diagnostics.h"
#include "bamddpg/ArmCommand.h"
#include "bamddpg/ArmObservation.h"
#include "bamddpg/ResetEpisode.h"
#include "bamddpg/envs/arm/arm_task.h"

namespace bamddpg {
namespace nodes {

class ArmSimNode {
 public:
  // Throws ParamError / ArmModelError naming the problem (missing robot_description, bad value).
  ArmSimNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

 private:
  void onCommand(const ArmCommand::ConstPtr& command);
  bool onReset(ResetEpisode::Request& request, ResetEpisode::Response& response);
  void onRealTimeTick(const ros::WallTimerEvent&);
  void startEpisode(uint64_t seed);
  void stepWith(const float* action);
  void publish();
  void publishClock();

  ros::NodeHandle nh_;
  std::unique_ptr<ArmTask> task_;
  bool real_time_ = false;
  bool publish_link_tf_ = true;
  std::string frame_prefix_;  // before every frame name (env0/ with several environments)
  bool publish_clock_ = false;
  ros::Time sim_time_;
  ros::Duration dt_;

  ArmObservation observation_;
  float held_action_[ArmTask::kActionSize] = {0, 0};
  uint32_t episode_ = 0;
  uint64_t stale_commands_ = 0;
  std::unique_ptr<AnswerDiagnostics> diagnostics_;  // steps taken and commands refused

  ros::Publisher observation_pub_, joint_state_pub_, clock_pub_;
  ros::Subscriber command_sub_;
  ros::ServiceServer reset_srv_;
  ros::WallTimer real_time_timer_, clock_timer_;
  tf2_ros::TransformBroadcaster tf_;
  sensor_msgs::JointState joint_state_;
};

}  // namespace nodes
}  // namespace bamddpg
