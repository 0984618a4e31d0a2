// The arm task of a remote arm_sim_node, seen through the core's Environment interface, so the
// trainer and the evaluator run the very same Algorithm 1 and evaluation code as in-process.
#pragma once

#include <ros/ros.h>

#include <condition_variable>
#include <mutex>
#include <string>

#include "bamddpg/ArmCommand.h"
#include "bamddpg/ArmObservation.h"
#include "ros_environment.h"

namespace bamddpg {
namespace nodes {

class RosArmEnvironment : public RosEnvironment {
 public:
  // `ns` is the environment's namespace (env0, env1, ...). Callbacks must be served by another
  // thread (an AsyncSpinner) while reset() and step() wait.
  RosArmEnvironment(ros::NodeHandle& nh, const std::string& ns, int index, double timeout_s, bool publish_transitions,
                    double dt);

  int stateSize() const override { return 7; }
  int actionSize() const override { return 2; }
  void reset(uint64_t episode_seed, Scalar* state) override;
  StepResult step(const Scalar* action, Scalar* next_state) override;

  uint32_t commandSubscribers() const override { return command_pub_.getNumSubscribers(); }
  ros::Time stamp() const override { return last_.header.stamp; }
  double stepSeconds() const override { return dt_; }

 private:
  void onObservation(const ArmObservation::ConstPtr& observation);
  // Waits for the observation of (episode, step), publishing `resend` again while it is missing.
  ArmObservation waitFor(uint32_t episode, uint32_t step, const ArmCommand* resend);

  int index_;
  ros::WallDuration timeout_;
  bool publish_transitions_;
  double dt_;
  ros::NodeHandle nh_;
  ros::Publisher command_pub_, transition_pub_;
  ros::Subscriber observation_sub_;
  ros::ServiceClient reset_client_;

  std::mutex mutex_;
  std::condition_variable arrived_;
  ArmObservation::ConstPtr newest_;
  ArmObservation last_;
  ArmCommand command_;
};

}  // namespace nodes
}  // namespace bamddpg
