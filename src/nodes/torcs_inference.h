// torcs_inference_node: a trained ensemble driving a TORCS car through torcs_bridge_node. Every
// car_state is answered with a car_command for the same race and step: the aggregated action
// (mean of the members'), recomputed every action_repeat packets and held in between, the control
// period the policy was trained with. The drive ends after `races` races, or when the car gets
// nowhere for give_up_after seconds of simulated time (gaveUp()); each lap's time is logged.
#pragma once

#include <ros/ros.h>

#include <memory>

#include "answer_diagnostics.h"
#include "bamddpg/CarState.h"
#include "bamddpg/envs/torcs/drive_watch.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/learning/ensemble.h"

namespace bamddpg {
namespace nodes {

class TorcsInferenceNode {
 public:
  // Throws CheckpointError / ParamError when the checkpoint is missing, damaged or does not fit.
  TorcsInferenceNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  // The car got nowhere for give_up_after s: the node shut ROS down.
  bool gaveUp() const { return gave_up_; }

 private:
  void onState(const CarState::ConstPtr& state);
  bool watch(const CarState& state);  // false once the drive is over
  void waitForRecorder();

  std::unique_ptr<Ensemble> ensemble_;
  TorcsTaskConfig task_;  // how the policy acts: its action repeat, pedals, gearbox and observation
  ros::Publisher command_pub_, spread_pub_;
  ros::Subscriber state_sub_;
  Vector state_, mean_, spread_;
  uint32_t race_ = 0;
  uint32_t step_ = 0;
  bool answered_ = false;
  int held_for_ = 0;  // packets the current action has answered
  std::unique_ptr<DriveWatch> watch_;
  bool gave_up_ = false;
  std::unique_ptr<AnswerDiagnostics> diagnostics_;
};

}  // namespace nodes
}  // namespace bamddpg
