// torcs_bridge_node: one TORCS car over the SCR protocol, as ROS topics. Every sensor packet is
// published as a CarState, and the packets of each command (those it held for, then the one
// awaiting the next command) once more together as a CarStep; the car_command answering a
// packet (same race and step) is sent back within the answer window, with automatic gears. Optionally the bridge starts
// the races itself (TorcsRace: headless races forked from one loaded TORCS) and starts a new one when a race ends or on
// the restart_race service, so one node is one complete environment; with a spare port the next race loads while this
// one is driven. Its own races also give the track's borders (our robot module writes them), which it latches as rviz
// markers. The link itself is the core's ScrLink (unit- tested without ROS); this node is its ROS adapter.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>
#include <string>
#include <vector>

#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/CarStep.h"
#include "bamddpg/RestartRace.h"
#include "bamddpg/envs/torcs/scr_link.h"
#include "car_views.h"
#include "inline_callback_queue.h"
#include "param_reader.h"

namespace bamddpg {
namespace nodes {

// The ROS adapter of ScrLink: parameters in, topics and the restart service out.
class TorcsBridge : private ScrLinkObserver {
 public:
  // Throws ParamError for a missing or invalid parameter (config/torcs_bridge.yaml).
  TorcsBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  ~TorcsBridge() override;
  // Drives the link until ROS shuts down or stop(); returns the exit code. `spin_node` serves
  // the node's callback queue on a spinner of its own (false: a host process spins it).
  int run(bool spin_node = true);
  // Thread-safe: ends run() within half a second.
  void stop() { link_->stop(); }

 private:
  // The SCR link's parameters (the client, the link, and with launch_races the races).
  ScrLinkConfig readLinkParams(const ParamReader& params, const ros::NodeHandle& private_nh);
  void readRaceParams(const ParamReader& params, const ros::NodeHandle& private_nh, ScrLinkConfig& link);
  // The topics and the restart service (track_markers: the races' track for rviz).
  void advertise(bool track_markers);
  void onSensors(const ScrSensors& sensors, uint32_t race, uint32_t step, double stamp_s) override;
  void onCommandAwaited(uint32_t race, uint32_t step) override;
  void onRaceEnd(uint32_t race) override;
  void onRepeat() override;
  void onIdentified(uint32_t race, const std::string& track) override;
  void onLog(ScrLinkLogLevel level, const std::string& text) override;
  bool keepRunning() override { return ros::ok(); }

  void onCommand(const CarCommand::ConstPtr& command);
  bool onRestart(RestartRace::Request& request, RestartRace::Response& response);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  // /clock at state_'s time; `limited`: at most clock_rate_limit a second.
  void publishClock(bool limited);
  // step_states_ as a CarStep (last_step_ then), after the last of its states.
  void publishStep();
  // Odometry, tf and the scans of the state just published.
  void publishViews();
  // The track's markers (latched) once per track, from the borders file our robot wrote.
  void publishTrack(const std::string& track);

  // Parameters.
  CarFrames frames_;
  bool publish_odometry_ = true;
  bool publish_scans_ = true;
  bool publish_track_ = true;  // with launch_races: our robot writes the borders
  bool publish_clock_ = false;
  double clock_rate_limit_ = 0.0;  // Hz of wall time (0: none)
  std::unique_ptr<RayLayout> track_rays_, focus_rays_;
  double min_rate_hz_ = 1.0, max_rate_hz_ = 1e6;  // the car_state rate that counts as healthy
  std::unique_ptr<ScrLink> link_;

  ros::NodeHandle nh_;
  ros::Publisher state_pub_, step_pub_, clock_pub_, odom_pub_, path_pub_, track_scan_pub_, focus_scan_pub_, track_pub_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  InlineCallbackQueue command_queue_;  // before command_sub_: the subscription goes first
  ros::Subscriber command_sub_;
  // The restart service waits for its race: on a queue and thread of its own, so that commands
  // and timers are never held up behind it (a second request waits behind the first).
  ros::CallbackQueue restart_queue_;
  ros::ServiceServer restart_srv_;
  diagnostic_updater::Updater updater_;
  std::unique_ptr<diagnostic_updater::HeaderlessTopicDiagnostic> rate_;
  ros::WallTimer diagnostics_timer_;

  // The link thread's own.
  CarState state_;                     // the packet being answered, published again while its command is missing
  std::vector<CarState> step_states_;  // the packets since the last one whose command was awaited
  CarStep::ConstPtr last_step_;        // the step published last, published again with state_
  ros::WallTime last_clock_;           // when /clock was last published
  std::string track_shown_;            // the track whose markers track_pub_ holds
  double last_yaw_ = 0.0;              // the previous packet's heading and stamp, for the odometry's yaw rate
  double last_yaw_stamp_s_ = -1.0;
  std::unique_ptr<DrivenPath> driven_path_;  // with publish_odometry
  std::string borders_dir_;                  // with publish_track: this bridge's own, removed with it
};

}  // namespace nodes
}  // namespace bamddpg
