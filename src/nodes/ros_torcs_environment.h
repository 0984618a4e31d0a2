// A TORCS car behind a torcs_bridge_node, seen through the core's Environment interface: reset()
// asks the bridge for a new race, step() sends one command that the bridge holds for the step's
// action_repeat ticks (CarCommand::hold) and reads every tick's state from the one CarStep the
// bridge publishes for them (car_step). Observation, reward and
// episode end are the core's TorcsTask, so training over ROS and in-process learn the same task.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <deque>
#include <string>
#include <vector>

#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/CarStep.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "ros_environment.h"

namespace bamddpg {
namespace nodes {

class RosTorcsEnvironment : public RosEnvironment {
 public:
  // `ns` is the bridge's namespace (env0, env1, ...). The states arrive on a callback queue of
  // the environment's own, which reset() and step() serve on their caller's thread: a state wakes
  // the thread that waits for it, not a spinner that would then wake it. Other callbacks (the
  // node's) need a spinner as usual.
  RosTorcsEnvironment(ros::NodeHandle& nh, const std::string& ns, const TorcsTaskConfig& task, double timeout_s,
                      double restart_timeout_s);

  int stateSize() const override { return task_.config().stateSize(); }
  int actionSize() const override { return kTorcsActionSize; }
  void reset(uint64_t episode_seed, Scalar* state) override;
  StepResult step(const Scalar* action, Scalar* next_state) override;

  uint32_t commandSubscribers() const override { return command_pub_.getNumSubscribers(); }
  ros::Time stamp() const override { return last_.header.stamp; }
  double stepSeconds() const override { return 0.02 * task_.config().action_repeat; }

  // The track of the next races (empty: the bridge's); needs a bridge that launches its races.
  void setTrack(const std::string& track) { track_ = track; }
  // Training on several tracks: episode n from now on races on tracks[n % size], the bridge's
  // spare loading the next one's meanwhile (as TorcsEnvironment's track_rotation).
  void rotateTracks(const std::vector<std::string>& tracks) {
    rotation_ = tracks;
    episodes_ = 0;
  }
  const TorcsTask& task() const { return task_; }
  // The race of the last reset (CarState.race).
  uint32_t race() const { return last_.race; }
  // Races whose first state was not finite, and episodes cut by a state that was not.
  uint64_t nonFiniteStates() const override { return non_finite_; }

 private:
  void onStep(const CarStep& step);
  // A new race through restart_race, its first state in last_; false (said) when the race sent
  // none within the time-out or ended first.
  bool restartRace();
  // A new persistent connection to restart_race, once the bridge serves it.
  void connectRestart();
  // The packet (race, step), publishing `resend` again while it is missing; false when the race
  // ended first (the bridge moved on to another race). Earlier packets are dropped.
  bool waitFor(uint32_t race, uint32_t step, const CarCommand* resend, CarState& state);

  TorcsTask task_;
  ros::WallDuration timeout_;
  double restart_timeout_s_;
  std::string track_;
  std::string next_track_;  // for the bridge's spare (empty: track_)
  std::vector<std::string> rotation_;
  size_t episodes_ = 0;
  ros::NodeHandle nh_;
  ros::Publisher command_pub_;
  ros::CallbackQueue state_queue_;  // before state_sub_: the subscription goes first
  ros::Subscriber state_sub_;
  ros::ServiceClient restart_client_;

  // States not read yet, oldest first: a held command's ticks come faster than they are read.
  // Only the thread in reset() or step() touches them (onStep runs there).
  std::deque<CarState> arrivals_;
  CarState last_;
  CarCommand command_;
  std::atomic<uint64_t> non_finite_{0};  // read by the diagnostics thread
};

}  // namespace nodes
}  // namespace bamddpg
