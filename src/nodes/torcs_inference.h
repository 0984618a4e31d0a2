// torcs_inference_node: a trained ensemble driving a TORCS car through torcs_bridge_node. Every
// car_state is answered with a car_command for the same race and step: the aggregated action
// (mean of the members'), recomputed every action_repeat packets and held in between, the control
// period the policy was trained with. A car that gets nowhere for give_up_after seconds of
// simulated time ends the drive (gaveUp()).
#pragma once

#include <ros/ros.h>

#include <memory>

#include "answer_diagnostics.h"
#include "bamddpg/CarState.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/learning/ensemble.h"

namespace bamddpg {
namespace nodes {

class TorcsInferenceNode {
 public:
  // Throws CheckpointError / ParamError when the checkpoint is missing, damaged or does not fit.
  TorcsInferenceNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  // The car got less than kMinProgress m further in give_up_after s: the node shut ROS down.
  bool gaveUp() const { return gave_up_; }

 private:
  void onState(const CarState::ConstPtr& state);
  bool watchProgress(const CarState& state);  // false once the drive is given up

  std::unique_ptr<Ensemble> ensemble_;
  int action_repeat_ = 1;
  BrakeMapping brake_mapping_ = BrakeMapping::kAffine;
  Gearbox gearbox_;
  ros::Publisher command_pub_, spread_pub_;
  ros::Subscriber state_sub_;
  Vector state_, mean_, spread_;
  uint32_t race_ = 0;
  uint32_t step_ = 0;
  bool answered_ = false;
  int held_for_ = 0;  // packets the current action has answered
  double give_up_after_s_ = 0.0;
  // The furthest distRaced of this race so far and the simulated time it was reached; the grid
  // before the start signal does not count.
  uint32_t progress_race_ = 0;
  double furthest_m_ = 0.0;
  double furthest_at_s_ = 0.0;
  bool watching_ = false;
  bool gave_up_ = false;
  std::unique_ptr<AnswerDiagnostics> diagnostics_;
};

}  // namespace nodes
}  // namespace bamddpg
