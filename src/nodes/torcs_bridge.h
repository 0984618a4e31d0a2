// torcs_bridge_node: one TORCS car over the SCR protocol, as ROS topics. Every sensor packet is
// published as a CarState; the car_command answering that packet (same race and step) is sent
// back within the answer window, with automatic gears. Optionally the bridge starts the races
// itself (TorcsRace: a headless TORCS per race) and starts a new one when a race ends or on the
// restart_race service, so one node is one complete environment; with a spare port the next race
// loads while this one is driven. Its own races also give the track's borders (our robot module
// writes them), which it latches as rviz markers.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/RestartRace.h"
#include "bamddpg/envs/scr_client.h"
#include "bamddpg/envs/torcs_race_rotation.h"
#include "car_views.h"

namespace bamddpg {
namespace nodes {

struct BridgeCounters {
  ScrClientCounters link;
  uint64_t commands_sent = 0;
  uint64_t late_commands = 0;   // packets whose command did not come within the window
  uint64_t stale_commands = 0;  // commands for another race than the one driven
  uint64_t invalid_commands = 0;  // NaN or infinite fields: refused
  uint64_t bad_times = 0;         // packets whose simulated time ran backwards or out of range
  uint64_t races_started = 0;
  uint64_t simulator_deaths = 0;  // a launched race that ended while driven
};

// Packet-to-command latency of the last answered packets (the bridge's own figure of merit: it
// covers publishing the state, the driver's computation and the command's way back).
class LatencyWindow {
 public:
  void add(double seconds);
  // The q-quantile (0..1) in microseconds; 0 when empty.
  double quantileUs(double q) const;

 private:
  static constexpr size_t kSize = 2000;
  std::vector<double> samples_;
  size_t next_ = 0;
};

class TorcsBridge {
 public:
  // Throws ParamError for a missing or invalid parameter (config/torcs_bridge.yaml).
  TorcsBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  ~TorcsBridge();
  // Drives the link until ROS shuts down; returns the exit code.
  int run();

 private:
  enum class Answered { kSent, kLate, kInterrupted };

  void onCommand(const CarCommand::ConstPtr& command);
  bool onRestart(RestartRace::Request& request, RestartRace::Response& response);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  // Starts a race when the bridge launches them; then identifies. False on shutdown.
  bool connect();
  // One race: packets in, commands out, until the race ends or a restart is asked for.
  void drive();
  // `arrived`: when the packet was received.
  Answered answer(const ScrSensors& sensors, uint32_t step, std::chrono::steady_clock::time_point arrived);
  void publishState(const ScrSensors& sensors, uint32_t step);
  // Odometry, tf and the scans of the state just published.
  void publishViews();
  // The track's markers (latched) once per track, from the borders file of the race just identified.
  void publishTrack();
  CarState state_;  // the packet being answered, published again while its command is missing
  void snapshotCounters();

  // Parameters.
  CarFrames frames_;
  bool publish_odometry_ = true;
  bool publish_scans_ = true;
  bool publish_track_ = true;  // with launch_races: our robot writes the borders
  std::unique_ptr<RayLayout> track_rays_, focus_rays_;
  bool sync_ = true;
  double window_s_ = 0.01;           // async: answer within this after the packet
  double command_timeout_s_ = 20.0;  // sync: wait this long for a command, then drive on
  double identify_timeout_s_ = 60.0;
  bool publish_clock_ = false;
  bool launch_races_ = false;
  TorcsRaceConfig race_config_;
  ScrClientConfig client_config_;

  // The link: with launch_races the active race's client (a spare race may load meanwhile),
  // else one client of the given server.
  ScrClient& client() { return races_ ? races_->client() : *client_; }
  ScrClientCounters linkCounters() const { return races_ ? races_->counters() : client_->counters(); }
  std::unique_ptr<ScrClient> client_;
  std::unique_ptr<TorcsRaceRotation> races_;
  ros::NodeHandle nh_;
  ros::Publisher state_pub_, clock_pub_, odom_pub_, track_scan_pub_, focus_scan_pub_, track_pub_;
  std::string track_shown_;  // the track whose markers track_pub_ holds
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;
  ros::Subscriber command_sub_;
  ros::ServiceServer restart_srv_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diagnostics_timer_;

  // The newest command and the restart request, shared with the callbacks.
  std::mutex mutex_;
  std::condition_variable changed_;
  CarCommand newest_;
  bool have_command_ = false;
  // Restart requests are numbered: a race identified while a request was made after its start
  // does not serve that request (the requester wants a race begun after it asked).
  uint64_t restart_requests_ = 0;
  uint64_t restarts_served_ = 0;
  bool restartPending() const { return restart_requests_ > restarts_served_; }
  std::string restart_track_;
  uint32_t race_number_ = 0;  // the race being driven (1, 2, ...), 0 before the first
  bool identified_ = false;
  BridgeCounters counters_;   // link counters copied in by the link thread; the rest counted here
  ros::WallTime last_packet_;
  LatencyWindow latency_;
  uint64_t packets_at_last_report_ = 0;
  ros::WallTime last_report_;

  // Link-thread state.
  double clock_base_ = 0.0;    // s of simulated time before the current race
  double last_stamp_s_ = 0.0;  // the latest CarState's stamp
  double race_origin_ = 0.0;   // the current race's clock at its first packet
  ScrCommand last_command_;
  double last_yaw_ = 0.0;  // the previous packet's heading and stamp, for the odometry's yaw rate
  double last_yaw_stamp_s_ = -1.0;
};

}  // namespace nodes
}  // namespace bamddpg
