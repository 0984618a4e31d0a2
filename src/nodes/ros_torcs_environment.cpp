#include "ros_torcs_environment.h"

#include <boost/make_shared.hpp>

#include <algorithm>
#include <chrono>

#include "bamddpg/RestartRace.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bridge_track_angles.h"
#include "car_state_conversions.h"

namespace bamddpg {
namespace nodes {

namespace {
// States (and messages) kept unread: every tick of a held command many times over; a reader that far behind
// has lost the race anyway (its waitFor sees a later step and cuts the episode).
constexpr uint32_t kMaxUnread = 256;
}  // namespace

RosTorcsEnvironment::RosTorcsEnvironment(ros::NodeHandle& nh, const std::string& ns, const TorcsTaskConfig& task,
                                         double timeout_s, double restart_timeout_s)
    : task_(task), timeout_(timeout_s), restart_timeout_s_(restart_timeout_s), nh_(nh, ns) {
  requireBridgeTrackAngles(nh_, task);
  command_pub_ = nh_.advertise<CarCommand>("car_command", 10);
  // One message per command rather than one per packet (car_state): a step of action_repeat
  // ticks crosses ROS once. Room for a pause between steps (the bridge repeats the last step
  // every 0.1 s while it waits; the repeats are dropped on reading).
  ros::SubscribeOptions options = ros::SubscribeOptions::create<CarStep>(
      "car_step", kMaxUnread, [this](const CarStep::ConstPtr& step) { onStep(*step); }, ros::VoidPtr(), &state_queue_);
  options.transport_hints = ros::TransportHints().tcpNoDelay();
  state_sub_ = nh_.subscribe(options);
}

void RosTorcsEnvironment::onStep(const CarStep& step) {
  for (const CarState& state : step.states) {
    // The bridge publishes a step again while its command is missing: keep each state once.
    const bool again =
        !arrivals_.empty() && (arrivals_.back().race > state.race ||
                               (arrivals_.back().race == state.race && arrivals_.back().step >= state.step));
    if (!again) arrivals_.push_back(state);
  }
  while (arrivals_.size() > kMaxUnread) arrivals_.pop_front();
}

bool RosTorcsEnvironment::waitFor(uint32_t race, uint32_t step, const CarCommand* resend, CarState& state) {
  // Packets of earlier races or steps are late arrivals and dropped; a later race means this one is over.
  const auto settled = [&] {
    while (!arrivals_.empty() &&
           (arrivals_.front().race < race || (arrivals_.front().race == race && arrivals_.front().step < step))) {
      arrivals_.pop_front();
    }
    return !ros::ok() || !arrivals_.empty();
  };
  // Wake up every 100 ms to notice a shutdown and to resend: a command published before the
  // connection is up is lost, and the bridge takes only the one for its packet, so resending is safe.
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::nanoseconds(timeout_.toNSec());
  // A bridge that ended (its node shut down or killed: its connection closed) is reported after
  // kBridgeGone rather than the whole time-out; a cut link keeps the connection and is waited for.
  constexpr auto kBridgeGone = std::chrono::seconds(5);
  auto connected_at = start;
  auto next_look = start + std::chrono::milliseconds(100);
  for (;;) {
    if (settled()) break;
    // Runs onStep on this thread for every step that came, waiting up to the next look for one.
    const double until_look = std::chrono::duration<double>(next_look - std::chrono::steady_clock::now()).count();
    state_queue_.callAvailable(ros::WallDuration(std::max(0.0, until_look)));
    if (settled()) break;
    const auto now = std::chrono::steady_clock::now();
    if (now < next_look) continue;
    next_look = now + std::chrono::milliseconds(100);
    if (now >= deadline) {
      throw std::runtime_error(nh_.resolveName("car_step") + ": no packet for race " + std::to_string(race) + " step " +
                               std::to_string(step) + " within " + std::to_string(timeout_.toSec()) +
                               " s (is torcs_bridge_node running, in sync mode?)");
    }
    if (state_sub_.getNumPublishers() > 0) connected_at = now;
    if (now - connected_at > kBridgeGone) {
      throw std::runtime_error(nh_.resolveName("car_step") + ": its bridge left (no publisher for 5 s) during race " +
                               std::to_string(race));
    }
    if (resend != nullptr) command_pub_.publish(*resend);
  }
  if (!ros::ok()) throw Interrupted("ROS is shutting down");
  if (arrivals_.front().race != race || arrivals_.front().step != step) return false;
  state = arrivals_.front();
  arrivals_.pop_front();
  return true;
}

void RosTorcsEnvironment::connectRestart() {
  // One connection for the run's races (persistent): roscpp now and then loses a call on a
  // connection of its own (non-persistent) when several threads of a process set theirs up at
  // once: call() false within milliseconds, the bridge never asked (7 of 90000 calls from 6
  // threads against stand-in bridges, none of 90000 on persistent connections; docs/testing.md).
  restart_client_ = nh_.serviceClient<RestartRace>("restart_race", true);
  if (!restart_client_.waitForExistence(ros::Duration(restart_timeout_s_))) {
    if (!ros::ok()) throw Interrupted("ROS is shutting down");
    throw std::runtime_error(restart_client_.getService() + " is not available (is torcs_bridge_node running?)");
  }
}

bool RosTorcsEnvironment::restartRace() {
  if (!ros::ok()) throw Interrupted("ROS is shutting down");
  // Made when there is none: the first race, or the bridge dropped it (a remote worker restarted,
  // say); then to whichever bridge serves restart_race now.
  const bool new_connection = !restart_client_.isValid();
  if (new_connection) connectRestart();
  RestartRace restart;
  restart.request.track = track_;
  restart.request.next_track = next_track_;
  bool answered = restart_client_.call(restart);
  if (!answered && new_connection && ros::ok()) {
    // The first call on a new connection is the one roscpp still loses now and then (3 threads
    // starting against real bridges: 9 of 54 new connections, in 8 of 18 starts); the bridge
    // never saw it.
    ROS_WARN("%s: the first call on a new connection got no answer; calling on another",
             restart_client_.getService().c_str());
    connectRestart();
    answered = restart_client_.call(restart);
  }
  if (!answered || !restart.response.success) {
    if (!ros::ok()) throw Interrupted("ROS is shutting down");
    throw std::runtime_error(
        restart_client_.getService() + " failed: " +
        (restart.response.message.empty() ? "no answer (did the bridge end?)" : restart.response.message));
  }
  try {
    if (waitFor(restart.response.race, 0, nullptr, last_)) return true;
    ROS_WARN("%s: race %u ended before its first packet", nh_.resolveName("car_step").c_str(), restart.response.race);
  } catch (const Interrupted&) {
    throw;
  } catch (const std::runtime_error& e) {
    ROS_WARN("%s", e.what());
  }
  return false;
}

void RosTorcsEnvironment::reset(uint64_t, Scalar* state) {
  // A race that sends no first state (within the step time-out), or not a finite one (a broken
  // publisher on car_step), is replaced by another, a few times, rather than ending the run.
  constexpr int kAttempts = 3;
  if (!rotation_.empty()) {
    track_ = rotation_[episodes_ % rotation_.size()];
    next_track_ = rotation_[(episodes_ + 1) % rotation_.size()];
    ++episodes_;
  }
  for (int attempt = 1;; ++attempt) {
    const bool started = restartRace();
    if (started && torcsSensorsFinite(fromMessage(last_))) break;
    if (started) ++non_finite_;
    if (attempt == kAttempts) {
      throw std::runtime_error(nh_.resolveName("car_step") + ": " + std::to_string(kAttempts) +
                               " races in a row sent no first state, or not a finite one");
    }
    if (started) {
      ROS_WARN("%s: race %u's first state is not finite; starting another", nh_.resolveName("car_step").c_str(),
               last_.race);
    }
  }
  task_.begin(fromMessage(last_), state);
}

StepResult RosTorcsEnvironment::step(const Scalar* action, Scalar* next_state) {
  // One command for the step, held for its other ticks (by our robot module in the bridge's
  // races, else by the bridge), and the step's states back as one CarStep: a step waits for one
  // round trip through ROS instead of one per tick. The car gets what it would get from a
  // command per tick: the same steer, throttle and brake, each tick's gear from its own speed.
  command_ = toCommand(task_.command(action), last_);
  command_.hold = static_cast<uint32_t>(task_.config().action_repeat - 1);
  // By pointer: a bridge in this process (bridges_in_trainer) takes it without serialisation.
  command_pub_.publish(boost::make_shared<CarCommand>(command_));
  for (bool step_over = false; !step_over;) {
    CarState next;
    if (!waitFor(last_.race, last_.step + 1, &command_, next)) {
      task_.cut();  // the race ended under the car (all laps run, or the simulator died)
      break;
    }
    last_ = next;
    step_over = task_.tick(fromMessage(last_));
  }
  if (task_.end() == TorcsEpisodeEnd::kBadSensors) ++non_finite_;
  return task_.finishStep(next_state);
}

}  // namespace nodes
}  // namespace bamddpg
