#include "ros_arm_environment.h"

#include <algorithm>

#include "bamddpg/ResetEpisode.h"
#include "bamddpg/Transition.h"

namespace bamddpg {
namespace nodes {

RosArmEnvironment::RosArmEnvironment(ros::NodeHandle& nh, const std::string& ns, int index, double timeout_s,
                                     bool publish_transitions, double dt)
    : index_(index), timeout_(timeout_s), publish_transitions_(publish_transitions), dt_(dt), nh_(nh, ns) {
  command_pub_ = nh_.advertise<ArmCommand>("command", 10);
  if (publish_transitions_) transition_pub_ = nh_.advertise<Transition>("transition", 100);
  observation_sub_ =
      nh_.subscribe("observation", 10, &RosArmEnvironment::onObservation, this, ros::TransportHints().tcpNoDelay());
  reset_client_ = nh_.serviceClient<ResetEpisode>("reset", true);
  command_.action.resize(2);
}

void RosArmEnvironment::onObservation(const ArmObservation::ConstPtr& observation) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    newest_ = observation;
  }
  arrived_.notify_all();
}

ArmObservation RosArmEnvironment::waitFor(uint32_t episode, uint32_t step, const ArmCommand* resend) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto matches = [&] { return !ros::ok() || (newest_ && newest_->episode == episode && newest_->step == step); };
  // Wake up every 100 ms to notice a shutdown (which does not notify this condition) and to send
  // the command again: a message published before the connection is up is lost, and arm_sim
  // ignores a repeated command once it has stepped, so resending is safe.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_.toNSec());
  while (!arrived_.wait_for(lock, std::chrono::milliseconds(100), matches)) {
    if (std::chrono::steady_clock::now() >= deadline) {
      throw std::runtime_error(nh_.resolveName("observation") + ": no observation for episode " +
                               std::to_string(episode) + " step " + std::to_string(step) + " within " +
                               std::to_string(timeout_.toSec()) + " s (is arm_sim_node running in lockstep mode?)");
    }
    if (resend != nullptr) command_pub_.publish(*resend);
  }
  if (!ros::ok()) throw Interrupted("ROS is shutting down");
  if (newest_->state.size() != 7) {
    throw std::runtime_error(nh_.resolveName("observation") + " has " + std::to_string(newest_->state.size()) +
                             " state values, the arm has 7");
  }
  return *newest_;
}

void RosArmEnvironment::reset(uint64_t episode_seed, Scalar* state) {
  if (!ros::ok()) throw Interrupted("ROS is shutting down");
  if (!reset_client_.isValid() || !reset_client_.exists()) {
    if (!reset_client_.waitForExistence(ros::Duration(timeout_.toSec()))) {
      if (!ros::ok()) throw Interrupted("ROS is shutting down");
      throw std::runtime_error(reset_client_.getService() + " is not available (is arm_sim_node running?)");
    }
    reset_client_ = nh_.serviceClient<ResetEpisode>("reset", true);
  }
  ResetEpisode reset;
  reset.request.seed = episode_seed;
  if (!reset_client_.call(reset)) {
    if (!ros::ok()) throw Interrupted("ROS is shutting down");
    throw std::runtime_error(reset_client_.getService() + " failed");
  }
  // The observation topic carries the same message; wait for it so no stale one is taken later.
  last_ = waitFor(reset.response.observation.episode, 0, nullptr);
  std::copy(last_.state.begin(), last_.state.end(), state);
}

StepResult RosArmEnvironment::step(const Scalar* action, Scalar* next_state) {
  command_.header.stamp = last_.header.stamp;
  command_.step = last_.step;
  command_.action.assign(action, action + 2);
  command_pub_.publish(command_);
  const ArmObservation next = waitFor(last_.episode, last_.step + 1, &command_);
  if (publish_transitions_) {
    Transition t;
    t.header.stamp = next.header.stamp;
    t.env = static_cast<uint32_t>(index_);
    t.state = last_.state;
    t.action = command_.action;
    t.reward = next.reward;
    t.next_state = next.state;
    t.terminal = next.terminal;
    transition_pub_.publish(t);
  }
  last_ = next;
  std::copy(next.state.begin(), next.state.end(), next_state);
  StepResult result;
  result.reward = next.reward;
  result.terminal = next.terminal;
  result.truncated = next.done && !next.terminal;
  result.success = next.success;
  return result;
}

}  // namespace nodes
}  // namespace bamddpg
