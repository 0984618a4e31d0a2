#include "torcs_bridge.h"

#include <rosgraph_msgs/Clock.h>
#include <unistd.h>
#include <boost/make_shared.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

#include "bridge_track_angles.h"
#include "car_state_conversions.h"
#include "param_reader.h"

namespace bamddpg {
namespace nodes {

namespace {

// The robot module is built next to the nodes (devel/lib/bamddpg/torcs_driver), wherever that is.
std::string besideThisExecutable(const std::string& name) {
  char path[4096];
  const ssize_t length = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (length <= 0) return name;
  std::string self(path, static_cast<size_t>(length));
  return self.substr(0, self.rfind('/') + 1) + name;
}

}  // namespace

ScrLinkConfig TorcsBridge::readLinkParams(const ParamReader& params, const ros::NodeHandle& private_nh) {
  ScrLinkConfig link;
  ScrClientConfig& client = link.client;
  client.server_address = params.get<std::string>("server_address");
  client.server_port = params.get<int>(
      "port", [](const int& v) { return v >= 1 && v <= 65535; }, "a UDP port (1..65535)");
  client.id = params.get<std::string>(
      "client_id", [](const std::string& v) { return !v.empty(); }, "non-empty");
  const auto angles = params.get<std::vector<double>>(
      "track_angles", [](const std::vector<double>& v) { return v.size() == kScrTrackSensors; },
      "a list of 19 angles in degrees");
  const std::string checkpoint = params.get<std::string>("policy_checkpoint");
  std::vector<double> asked;
  try {
    asked = bridgeTrackAngles(angles, checkpoint);
  } catch (const std::exception& e) {
    throw ParamError("parameter " + private_nh.resolveName("policy_checkpoint") + ": " + e.what());
  }
  if (asked != angles) {
    ROS_INFO("torcs_bridge: the track sensors along %s, the angles %s stores (parameter track_angles: %s)",
             settingList(asked).c_str(), checkpoint.c_str(), settingList(angles).c_str());
  }
  std::copy(asked.begin(), asked.end(), client.track_angles.begin());
  client.identify_resend_s = params.positive("identify_resend");
  link.sync = params.get<bool>("sync");
  link.answer_window_s = params.positive("answer_window");
  link.command_timeout_s = params.positive("command_timeout");
  link.identify_timeout_s = params.positive("identify_timeout");
  link.launch_races = params.get<bool>("launch_races");
  link.server_holds = link.launch_races;  // its races run our robot module
  if (link.launch_races) readRaceParams(params, private_nh, link);
  return link;
}

void TorcsBridge::readRaceParams(const ParamReader& params, const ros::NodeHandle& private_nh, ScrLinkConfig& link) {
  link.race.race_script = params.get<std::string>("race_script");
  link.race.driver_dir = params.get<std::string>("driver_dir");
  if (link.race.driver_dir.empty()) link.race.driver_dir = besideThisExecutable("torcs_driver");
  link.race.track = params.get<std::string>("track");
  link.race.laps = params.positiveInt("laps");
  link.race.port = link.client.server_port;
  link.race.sync = link.sync;
  // One file for this bridge's races (active and spare race the same track): each writes it
  // whole. In a directory of the bridge's own, made with a name no other user can foresee: a
  // fixed name in /tmp could be a symlink planted to make the race write elsewhere.
  if (publish_track_) {
    char dir[] = "/tmp/bamddpg_bridge_XXXXXX";
    if (::mkdtemp(dir) == nullptr)
      throw ParamError(std::string("cannot make a directory in /tmp: ") + std::strerror(errno));
    borders_dir_ = dir;
    link.race.borders_file = borders_dir_ + "/track_borders.txt";
  }
  // The next race loads there while this one is driven (0: each race starts when needed).
  link.spare_port = params.nonNegativeInt("spare_port");
  if (link.spare_port == link.race.port || link.spare_port > 65535) {
    throw ParamError("parameter " + private_nh.resolveName("spare_port") + " must be 0 or a UDP port other than port");
  }
}

void TorcsBridge::advertise(bool track_markers) {
  state_pub_ = nh_.advertise<CarState>("car_state", 10);
  step_pub_ = nh_.advertise<CarStep>("car_step", 10);
  if (publish_clock_) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  if (publish_odometry_) {
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    // A pose every 0.2 s of racing: a lap of the longest road track fits in the 5000 kept.
    driven_path_ = std::make_unique<DrivenPath>(frames_, 0.2, 5000);
    path_pub_ = nh_.advertise<nav_msgs::Path>("driven_path", 1, true);
    tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  }
  if (publish_scans_) {
    track_scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("track_scan", 10);
    focus_scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("focus_scan", 10);
  }
  if (track_markers) track_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("track_markers", 1, true);
  // Commands are handed to the link where they arrive (roscpp's network thread): the link thread
  // waiting for one wakes once, not after a spinner thread woke first.
  ros::SubscribeOptions command_options = ros::SubscribeOptions::create<CarCommand>(
      "car_command", 10, [this](const CarCommand::ConstPtr& command) { onCommand(command); }, ros::VoidPtr(),
      &command_queue_);
  command_options.transport_hints = ros::TransportHints().tcpNoDelay();
  command_sub_ = nh_.subscribe(command_options);
  ros::AdvertiseServiceOptions restart_options;
  restart_options.init<RestartRace::Request, RestartRace::Response>(
      "restart_race",
      [this](RestartRace::Request& request, RestartRace::Response& response) { return onRestart(request, response); });
  restart_options.callback_queue = &restart_queue_;
  restart_srv_ = nh_.advertiseService(restart_options);
}

TorcsBridge::TorcsBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh) : nh_(nh), updater_(nh, private_nh) {
  const ParamReader params(private_nh);
  min_rate_hz_ = params.positive("min_packet_rate");
  publish_clock_ = params.get<bool>("publish_clock");
  clock_rate_limit_ = params.nonNegative("clock_rate_limit");
  frames_.odom = params.get<std::string>(
      "odom_frame", [](const std::string& v) { return !v.empty(); }, "a frame name");
  frames_.base = params.get<std::string>(
      "base_frame", [](const std::string& v) { return !v.empty(); }, "a frame name");
  publish_odometry_ = params.get<bool>("publish_odometry");
  publish_scans_ = params.get<bool>("publish_scans");
  publish_track_ = params.get<bool>("publish_track");
  const ScrLinkConfig link = readLinkParams(params, private_nh);
  try {
    track_rays_ = std::make_unique<RayLayout>(
        std::vector<double>(link.client.track_angles.begin(), link.client.track_angles.end()));
  } catch (const std::invalid_argument& e) {
    throw ParamError("parameter " + private_nh.resolveName("track_angles") + ": " + e.what());
  }
  focus_rays_ = std::make_unique<RayLayout>(focusAngles(0.0));  // the bridge sends no focus: SCR's 0
  try {
    link_ = std::make_unique<ScrLink>(link);
  } catch (const std::invalid_argument& e) {
    throw ParamError(e.what());
  }
  advertise(link.launch_races && publish_track_);
  updater_.setHardwareIDf("scr:%s:%d", link.client.server_address.c_str(), link.client.server_port);
  updater_.add("SCR link", this, &TorcsBridge::diagnose);
  // The packet rate: car_state over the last 5 s, a warning below min_packet_rate.
  rate_ = std::make_unique<diagnostic_updater::HeaderlessTopicDiagnostic>(
      "SCR link car_state", updater_, diagnostic_updater::FrequencyStatusParam(&min_rate_hz_, &max_rate_hz_, 0.0, 5));
  diagnostics_timer_ =
      nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.update(); });
  ROS_INFO("torcs_bridge: SCR server %s:%d, %s%s", link.client.server_address.c_str(), link.client.server_port,
           link.sync ? "synchronous" : "answer window",
           link.launch_races ? (", racing on " + link.race.track).c_str() : "");
}

TorcsBridge::~TorcsBridge() {
  if (borders_dir_.empty()) return;
  std::error_code error;  // a race's partial file included
  std::filesystem::remove_all(borders_dir_, error);
}

void TorcsBridge::onIdentified(uint32_t /*race*/, const std::string& track) { publishTrack(track); }

void TorcsBridge::onLog(ScrLinkLogLevel level, const std::string& text) {
  switch (level) {
    case ScrLinkLogLevel::kInfo:
      ROS_INFO("torcs_bridge: %s", text.c_str());
      break;
    case ScrLinkLogLevel::kWarn:
      ROS_WARN("torcs_bridge: %s", text.c_str());
      break;
    case ScrLinkLogLevel::kError:
      ROS_ERROR("torcs_bridge: %s", text.c_str());
      break;
  }
}

void TorcsBridge::publishTrack(const std::string& track) {
  if (!track_pub_ || track.empty() || track == track_shown_) return;
  try {
    track_pub_.publish(trackMarkers(readTrackBorders(link_->config().race.borders_file), frames_));
    track_shown_ = track;
    ROS_INFO("torcs_bridge: the markers of %s published on %s", track.c_str(), track_pub_.getTopic().c_str());
  } catch (const std::runtime_error& e) {
    ROS_WARN_THROTTLE(60.0, "torcs_bridge: no track markers for %s: %s", track.c_str(), e.what());
  }
}

void TorcsBridge::onCommand(const CarCommand::ConstPtr& command) {
  DriveCommand drive;
  drive.race = command->race;
  drive.step = command->step;
  drive.steer = command->steer;
  drive.throttle = command->throttle;
  drive.brake = command->brake;
  drive.hold = command->hold;
  drive.gearbox.downshift_margin = command->downshift_margin_kmh;
  UpshiftSpeeds& upshifts = drive.gearbox.upshifts;
  if (!command->upshift_kmh.empty()) {
    // A wrong count is as unusable as a NaN: the link refuses and counts both.
    upshifts.fill(std::numeric_limits<double>::quiet_NaN());
    if (command->upshift_kmh.size() == upshifts.size()) {
      std::copy(command->upshift_kmh.begin(), command->upshift_kmh.end(), upshifts.begin());
    }
  }
  if (link_->offerCommand(drive) == CommandVerdict::kInvalid) {
    ROS_ERROR_THROTTLE(1.0,
                       "torcs_bridge: refused %lu car_commands with NaN or infinite fields, upshift_kmh "
                       "not 5 ascending speeds, or a negative downshift_margin_kmh",
                       static_cast<unsigned long>(link_->status().counters.invalid_commands));
  }
}

bool TorcsBridge::onRestart(RestartRace::Request& request, RestartRace::Response& response) {
  const RestartOutcome outcome =
      link_->requestRestart(request.track, link_->config().identify_timeout_s + 15.0, request.next_track);
  response.success = outcome.success;
  response.race = outcome.race;
  response.message = outcome.message;
  return true;
}

void TorcsBridge::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const ScrLinkStatus s = link_->status();
  const ScrLinkCounters& c = s.counters;
  if (s.failed_starts >= kScrLinkFailedStartsReported) {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR,
                    "%d races in a row ended before they identified (is port %d held by another program?)",
                    s.failed_starts, link_->config().race.port);
  } else if (!s.identified) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "not identified with the SCR server");
  } else if (s.silent_s > 2.0) {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "no packet for %.1f s", s.silent_s);
  } else if (c.link.bad_packets + c.link.foreign_packets + c.late_commands > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "driving; bad, foreign or late packets seen");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "driving");
  }
  status.add("race", s.race);
  status.add("failed race starts in a row", s.failed_starts);
  status.addf("packet to command p50 (us)", "%.0f", s.latency_p50_us);
  status.addf("packet to command p99 (us)", "%.0f", s.latency_p99_us);
  status.add("sensor packets", c.link.sensor_packets);
  status.add("commands sent", c.commands_sent);
  status.add("held commands", c.held_commands);
  status.add("late commands", c.late_commands);
  status.add("stale commands", c.stale_commands);
  status.add("invalid commands", c.invalid_commands);
  status.add("bad simulated times", c.bad_times);
  status.add("bad packets", c.link.bad_packets);
  status.add("foreign packets", c.link.foreign_packets);
  status.add("receive timeouts", c.link.timeouts);
  status.add("identifications", c.link.identifications);
  status.add("server restarts", c.link.restarts);
  status.add("server shutdowns", c.link.shutdowns);
  status.add("races started", c.races_started);
  status.add("simulator deaths", c.simulator_deaths);
}

void TorcsBridge::onSensors(const ScrSensors& sensors, uint32_t race, uint32_t step, double stamp_s) {
  const ros::Time stamp = ros::Time().fromSec(stamp_s);  // the link keeps it in ros::Time's range
  state_.header.stamp = stamp;
  state_.header.frame_id = frames_.base;
  state_.race = race;
  state_.step = step;
  toMessage(sensors, state_);
  state_pub_.publish(state_);
  step_states_.push_back(state_);
  rate_->tick();
  publishViews();
}

void TorcsBridge::publishClock(bool limited) {
  if (!publish_clock_) return;
  // Every node of a sim-time system reads /clock: one message per packet (thousands a second
  // while training) would cost them all more than the driving does.
  const ros::WallTime now = ros::WallTime::now();
  if (limited && clock_rate_limit_ > 0.0 && (now - last_clock_).toSec() < 1.0 / clock_rate_limit_) return;
  last_clock_ = now;
  rosgraph_msgs::Clock clock;
  clock.clock = state_.header.stamp;
  clock_pub_.publish(clock);
}

void TorcsBridge::publishStep() {
  // A message of its own each time, published by pointer: a subscriber in this process (a
  // trainer hosting its bridges) gets it without a copy or serialisation.
  auto step = boost::make_shared<CarStep>();
  step->header = state_.header;
  step->states.swap(step_states_);
  step_states_.reserve(step->states.size());
  last_step_ = step;
  step_pub_.publish(last_step_);
}

void TorcsBridge::onCommandAwaited(uint32_t /*race*/, uint32_t /*step*/) {
  publishClock(true);
  publishStep();
}

void TorcsBridge::onRaceEnd(uint32_t /*race*/) {
  // The ticks a held command drove before the race ended, for a driver that sums them.
  if (!step_states_.empty()) publishStep();
}

void TorcsBridge::onRepeat() {
  publishClock(false);  // a paused race's time, whatever the limit skipped
  state_pub_.publish(state_);
  if (last_step_) step_pub_.publish(last_step_);
}

void TorcsBridge::publishViews() {
  if (publish_odometry_ && state_.has_pose) {
    // SCR sends no yaw rate: the heading's change since the previous packet of this race.
    const double stamp_s = state_.header.stamp.toSec();
    double yaw_rate = 0.0;
    if (state_.step > 0 && last_yaw_stamp_s_ >= 0.0 && stamp_s > last_yaw_stamp_s_) {
      yaw_rate = std::remainder(state_.yaw - last_yaw_, 2.0 * M_PI) / (stamp_s - last_yaw_stamp_s_);
    }
    last_yaw_ = state_.yaw;
    last_yaw_stamp_s_ = stamp_s;
    // Built only for a subscriber: per packet, thousands a second in training, read by none.
    if (odom_pub_.getNumSubscribers() > 0) odom_pub_.publish(toOdometry(state_, frames_, yaw_rate));
    tf_broadcaster_->sendTransform(toTransform(state_, frames_));
    if (driven_path_->add(state_)) path_pub_.publish(driven_path_->path());
  }
  if (publish_scans_ && track_scan_pub_.getNumSubscribers() > 0) {
    track_scan_pub_.publish(track_rays_->scan(state_.track.data(), state_.header, kScrRayRange));
  }
  if (publish_scans_ && focus_scan_pub_.getNumSubscribers() > 0) {
    focus_scan_pub_.publish(focus_rays_->scan(state_.focus.data(), state_.header, kScrRayRange));
  }
}

int TorcsBridge::run(bool spin_node) {
  ros::AsyncSpinner spinner(1);  // timers and the track markers while the link waits
  ros::AsyncSpinner restarts(1, &restart_queue_);
  if (spin_node) spinner.start();
  restarts.start();
  link_->run(*this);  // until ROS shuts down; wakes the restart requests still waiting
  return 0;
}

}  // namespace nodes
}  // namespace bamddpg
