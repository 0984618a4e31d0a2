#include "torcs_inference.h"

#include "bamddpg/ActionSpread.h"
#include "bamddpg/CarCommand.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bridge_track_angles.h"
#include "car_state_conversions.h"
#include "param_reader.h"
#include "policy_loader.h"
#include "torcs_trainer_setup.h"
#include "wait_for_recorder.h"

namespace bamddpg {
namespace nodes {

TorcsInferenceNode::TorcsInferenceNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const ParamReader params(private_nh);
  const std::string path = params.get<std::string>("checkpoint");
  const TorcsTaskConfig configured = readTorcsPolicy(params);
  DriveWatchConfig watch;
  watch.give_up_after_s = params.nonNegative("give_up_after");
  watch.races = params.nonNegativeInt("races");
  watch_ = std::make_unique<DriveWatch>(watch);
  // The parameters first, every one checked, then the file.
  task_ = torcsDrivingTask(path, configured, "torcs_inference");
  requireBridgeTrackAngles(nh, task_);
  ensemble_ = loadPolicy(path, task_.stateSize(), kTorcsActionSize, "the TORCS task");
  state_ = Vector::Zero(task_.stateSize());
  mean_ = Vector::Zero(kTorcsActionSize);
  spread_ = Vector::Zero(kTorcsActionSize);
  command_pub_ = nh.advertise<CarCommand>("car_command", 10);
  spread_pub_ = nh.advertise<ActionSpread>("spread", 10);
  diagnostics_ = std::make_unique<AnswerDiagnostics>(private_nh, "Inference", "packets");
  if (params.get<bool>("wait_for_recorder")) waitForRecorder();
  state_sub_ = nh.subscribe("car_state", 10, &TorcsInferenceNode::onState, this, ros::TransportHints().tcpNoDelay());
  ROS_INFO("torcs_inference: %d members from %s, a new action every %d packets", ensemble_->size(), path.c_str(),
           task_.action_repeat);
}

void TorcsInferenceNode::waitForRecorder() {
  // The bridge waits for the first answer (sync), so the race waits too. The recorder's
  // subscription to car_command, beside the bridge's, is the sign it is ready.
  if (!nodes::waitForRecorder([this] { return command_pub_.getNumSubscribers() >= 2; })) {
    ROS_WARN("torcs_inference: no recorder subscribed within 30 s; driving anyway");
  }
}

bool TorcsInferenceNode::watch(const CarState& state) {
  DrivePacket packet;
  packet.race = state.race;
  packet.sim_time_s = state.header.stamp.toSec();
  packet.lap_time_s = state.cur_lap_time;
  packet.last_lap_s = state.last_lap_time;
  packet.dist_raced_m = state.dist_raced;
  switch (watch_->observe(packet)) {
    case DriveWatch::Verdict::kDriving:
      return !watch_->over();
    case DriveWatch::Verdict::kLapCompleted:
      ROS_INFO("torcs_inference: race %u, lap %d: %.2f s", state.race, watch_->lapsThisRace(), state.last_lap_time);
      return true;
    case DriveWatch::Verdict::kGiveUp:
      gave_up_ = true;
      ROS_ERROR(
          "torcs_inference: the car got less than %.0f m further in %.0f s of simulated time, %.0f m from the start "
          "line (track position %.2f, %.1f m/s): giving up the drive (give_up_after)",
          watch_->config().min_progress_m, watch_->config().give_up_after_s, state.dist_from_start, state.track_pos,
          state.speed_x);
      break;
    case DriveWatch::Verdict::kRacesDone:
      // TORCS can end a race before its laps (seen: a car off the track for 5 minutes of simulated time).
      ROS_INFO("torcs_inference: drove the %d race(s) asked for (races), %d lap(s) completed in the last: done",
               watch_->racesDriven(), watch_->lapsThisRace());
      break;
  }
  ros::shutdown();
  return false;
}

void TorcsInferenceNode::onState(const CarState::ConstPtr& state) {
  const ros::WallTime arrived = ros::WallTime::now();
  if (!watch(*state)) return;
  // The bridge publishes a packet again while its command is missing: answer it again with the same command.
  const bool repeat = state->race == race_ && state->step == step_ && answered_;
  // A new race, or the end of the held period: act on this packet's sensors. Sensors that are
  // not finite (a broken simulator or message) would make every member's action NaN: the packet
  // is answered with the action held so far, and the next packet tries again.
  const bool acts = !repeat && (state->race != race_ || held_for_ >= task_.action_repeat);
  if (acts) {
    if (state->race != race_) mean_.setZero();  // a new race: nothing held before its first action
    torcsObservation(task_, fromMessage(*state), mean_.data(), state_.data());
  }
  const bool refused = acts && !state_.allFinite();
  if (refused) {
    ROS_WARN_THROTTLE(5.0, "torcs_inference: race %u step %u has non-finite sensors; the last action is held",
                      state->race, state->step);
  } else if (acts) {
    race_ = state->race;
    held_for_ = 0;
    ensemble_->aggregateAct(state_.data(), mean_.data(), spread_.data());
    if (spread_pub_.getNumSubscribers() > 0) {
      ActionSpread spread;
      spread.header = state->header;
      spread.mean.assign(mean_.data(), mean_.data() + mean_.size());
      spread.std.assign(spread_.data(), spread_.data() + spread_.size());
      const Matrix& members = ensemble_->memberActions();
      spread.members.assign(members.data(), members.data() + members.size());
      spread_pub_.publish(spread);
    }
  }
  if (!repeat && !refused) ++held_for_;
  step_ = state->step;
  answered_ = true;
  const CarCommand command = toCommand(torcsCommand(mean_.data(), 0.0, task_.pedals, task_.gearbox), *state);
  command_pub_.publish(command);
  if (refused) {
    diagnostics_->refused();
  } else {
    diagnostics_->answered((ros::WallTime::now() - arrived).toSec());
  }
}

}  // namespace nodes
}  // namespace bamddpg
