#include "ros_torcs_environment.h"

#include "bamddpg/RestartRace.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "car_state_conversions.h"

namespace bamddpg {
namespace nodes {

RosTorcsEnvironment::RosTorcsEnvironment(ros::NodeHandle& nh, const std::string& ns, const TorcsTaskConfig& task,
                                         double timeout_s, double restart_timeout_s)
    : task_(task), timeout_(timeout_s), restart_timeout_s_(restart_timeout_s), nh_(nh, ns) {
  command_pub_ = nh_.advertise<CarCommand>("car_command", 10);
  state_sub_ = nh_.subscribe("car_state", 10, &RosTorcsEnvironment::onState, this, ros::TransportHints().tcpNoDelay());
  restart_client_ = nh_.serviceClient<RestartRace>("restart_race");
}

void RosTorcsEnvironment::onState(const CarState::ConstPtr& state) {
  // Enough for every tick of a held command many times over; a reader that far behind has lost
  // the race anyway (its waitFor sees a later step and cuts the episode).
  constexpr size_t kMaxUnread = 256;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // The bridge publishes a state again while its command is missing: keep it once.
    const bool again =
        !arrivals_.empty() && arrivals_.back()->race == state->race && arrivals_.back()->step == state->step;
    if (!again) arrivals_.push_back(state);
    if (arrivals_.size() > kMaxUnread) arrivals_.pop_front();
  }
  arrived_.notify_all();
}

bool RosTorcsEnvironment::waitFor(uint32_t race, uint32_t step, const CarCommand* resend, CarState& state) {
  std::unique_lock<std::mutex> lock(mutex_);
  // Packets of earlier races or steps are late arrivals and dropped; a later race means this one is over.
  const auto settled = [&] {
    while (!arrivals_.empty() &&
           (arrivals_.front()->race < race || (arrivals_.front()->race == race && arrivals_.front()->step < step))) {
      arrivals_.pop_front();
    }
    return !ros::ok() || !arrivals_.empty();
  };
  // Wake up every 100 ms to notice a shutdown and to resend: a command published before the
  // connection is up is lost, and the bridge takes only the one for its packet, so resending is safe.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_.toNSec());
  while (!arrived_.wait_for(lock, std::chrono::milliseconds(100), settled)) {
    if (std::chrono::steady_clock::now() >= deadline) {
      throw std::runtime_error(nh_.resolveName("car_state") + ": no packet for race " + std::to_string(race) +
                               " step " + std::to_string(step) + " within " + std::to_string(timeout_.toSec()) +
                               " s (is torcs_bridge_node running, in sync mode?)");
    }
    if (resend != nullptr) command_pub_.publish(*resend);
  }
  if (!ros::ok()) throw Interrupted("ROS is shutting down");
  const CarState::ConstPtr next = arrivals_.front();
  if (next->race != race || next->step != step) return false;
  arrivals_.pop_front();
  state = *next;
  return true;
}

void RosTorcsEnvironment::restartRace() {
  if (!ros::ok()) throw Interrupted("ROS is shutting down");
  if (!restart_client_.waitForExistence(ros::Duration(restart_timeout_s_))) {
    if (!ros::ok()) throw Interrupted("ROS is shutting down");
    throw std::runtime_error(restart_client_.getService() + " is not available (is torcs_bridge_node running?)");
  }
  RestartRace restart;
  restart.request.track = track_;
  restart.request.next_track = next_track_;
  // A call that failed in transport (call() false: no connection or no answer, as seen with
  // three trainer threads calling their bridges at once) is made once more. Each request starts
  // a new race, so a repeated one only replaces a race nobody drives yet.
  bool answered = restart_client_.call(restart);
  if (!answered && ros::ok()) {
    ROS_WARN("%s: no answer; asking once more", restart_client_.getService().c_str());
    answered = restart_client_.call(restart);
  }
  if (!answered || !restart.response.success) {
    if (!ros::ok()) throw Interrupted("ROS is shutting down");
    throw std::runtime_error(restart_client_.getService() + " failed: " + restart.response.message);
  }
  if (!waitFor(restart.response.race, 0, nullptr, last_)) {
    throw std::runtime_error(nh_.resolveName("car_state") + ": race " + std::to_string(restart.response.race) +
                             " ended before its first packet");
  }
}

void RosTorcsEnvironment::reset(uint64_t, Scalar* state) {
  // A first state that is not finite (a broken publisher on car_state) starts another race, a
  // few times, rather than ending the training run.
  constexpr int kAttempts = 3;
  if (!rotation_.empty()) {
    track_ = rotation_[episodes_ % rotation_.size()];
    next_track_ = rotation_[(episodes_ + 1) % rotation_.size()];
    ++episodes_;
  }
  for (int attempt = 1;; ++attempt) {
    restartRace();
    if (torcsSensorsFinite(fromMessage(last_))) break;
    if (attempt == kAttempts) {
      throw std::runtime_error(nh_.resolveName("car_state") + ": the first state of " + std::to_string(kAttempts) +
                               " races in a row was not finite");
    }
    ROS_WARN("%s: race %u's first state is not finite; starting another", nh_.resolveName("car_state").c_str(),
             last_.race);
  }
  task_.begin(fromMessage(last_), state);
}

StepResult RosTorcsEnvironment::step(const Scalar* action, Scalar* next_state) {
  // One command for the step; the bridge answers the step's other ticks with it at once, so a
  // step waits for one round trip through ROS instead of one per tick. The car gets what it would
  // get from a command per tick: the same steer, throttle and brake, the bridge's gear per tick.
  command_ = toCommand(task_.command(action), last_);
  command_.hold = static_cast<uint32_t>(task_.config().action_repeat - 1);
  command_pub_.publish(command_);
  for (bool step_over = false; !step_over;) {
    CarState next;
    if (!waitFor(last_.race, last_.step + 1, &command_, next)) {
      task_.cut();  // the race ended under the car (all laps run, or the simulator died)
      break;
    }
    last_ = next;
    step_over = task_.tick(fromMessage(last_));
  }
  return task_.finishStep(next_state);
}

}  // namespace nodes
}  // namespace bamddpg
