#include "torcs_bridge.h"

#include <rosgraph_msgs/Clock.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "bamddpg/envs/torcs_task.h"
#include "car_state_conversions.h"
#include "param_reader.h"

namespace bamddpg {
namespace nodes {

namespace {

constexpr double kTickSeconds = 0.02;  // TORCS calls its robots every 20 ms of simulated time
constexpr double kMaxStampSeconds = 4.0e9;  // below ros::Time's 2^32 s

// The robot module is built next to the nodes (devel/lib/bamddpg/torcs_driver), wherever that is.
std::string besideThisExecutable(const std::string& name) {
  char path[4096];
  const ssize_t length = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (length <= 0) return name;
  std::string self(path, static_cast<size_t>(length));
  return self.substr(0, self.rfind('/') + 1) + name;
}

}  // namespace

void LatencyWindow::add(double seconds) {
  if (samples_.size() < kSize) {
    samples_.push_back(seconds);
  } else {
    samples_[next_] = seconds;
    next_ = (next_ + 1) % kSize;
  }
}

double LatencyWindow::quantileUs(double q) const {
  if (samples_.empty()) return 0.0;
  std::vector<double> sorted = samples_;
  const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(q * static_cast<double>(sorted.size())));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  return sorted[k] * 1e6;
}

TorcsBridge::TorcsBridge(ros::NodeHandle& nh, ros::NodeHandle& private_nh) : nh_(nh), updater_(nh, private_nh) {
  const ParamReader params(private_nh);
  client_config_.server_address = params.get<std::string>("server_address");
  client_config_.server_port =
      params.get<int>("port", [](const int& v) { return v >= 1 && v <= 65535; }, "a UDP port (1..65535)");
  client_config_.id = params.get<std::string>("client_id", [](const std::string& v) { return !v.empty(); }, "non-empty");
  const auto angles = params.get<std::vector<double>>(
      "track_angles", [](const std::vector<double>& v) { return v.size() == kScrTrackSensors; },
      "a list of 19 angles in degrees");
  std::copy(angles.begin(), angles.end(), client_config_.track_angles.begin());
  client_config_.identify_resend_s = params.positive("identify_resend");
  try {
    client_config_.validate();
  } catch (const std::invalid_argument& e) {
    throw ParamError(e.what());
  }
  sync_ = params.get<bool>("sync");
  window_s_ = params.positive("answer_window");
  command_timeout_s_ = params.positive("command_timeout");
  identify_timeout_s_ = params.positive("identify_timeout");
  publish_clock_ = params.get<bool>("publish_clock");
  frames_.odom = params.get<std::string>("odom_frame", [](const std::string& v) { return !v.empty(); }, "a frame name");
  frames_.base = params.get<std::string>("base_frame", [](const std::string& v) { return !v.empty(); }, "a frame name");
  publish_odometry_ = params.get<bool>("publish_odometry");
  publish_scans_ = params.get<bool>("publish_scans");
  publish_track_ = params.get<bool>("publish_track");
  try {
    track_rays_ = std::make_unique<RayLayout>(angles);
  } catch (const std::invalid_argument& e) {
    throw ParamError("parameter " + private_nh.resolveName("track_angles") + ": " + e.what());
  }
  focus_rays_ = std::make_unique<RayLayout>(focusAngles(0.0));  // the bridge sends no focus: SCR's 0
  launch_races_ = params.get<bool>("launch_races");
  if (launch_races_) {
    race_config_.race_script = params.get<std::string>("race_script");
    race_config_.driver_dir = params.get<std::string>("driver_dir");
    if (race_config_.driver_dir.empty()) race_config_.driver_dir = besideThisExecutable("torcs_driver");
    race_config_.track = params.get<std::string>("track");
    race_config_.laps = params.positiveInt("laps");
    race_config_.port = client_config_.server_port;
    race_config_.sync = sync_;
    // One file for this bridge's races (active and spare race the same track): each writes it whole.
    if (publish_track_) {
      race_config_.borders_file = "/tmp/bamddpg_track_borders_" + std::to_string(::getpid()) + "_" +
                                  std::to_string(race_config_.port) + ".txt";
    }
    // The next race loads there while this one is driven (0: each race starts when needed).
    const int spare_port = params.nonNegativeInt("spare_port");
    if (spare_port == race_config_.port || spare_port > 65535) {
      throw ParamError("parameter " + private_nh.resolveName("spare_port") + " must be 0 or a UDP port other than port");
    }
    try {
      races_ = std::make_unique<TorcsRaceRotation>(race_config_, spare_port, client_config_);
    } catch (const std::invalid_argument& e) {
      throw ParamError(e.what());
    }
  } else {
    client_ = std::make_unique<ScrClient>(client_config_);
  }

  state_pub_ = nh_.advertise<CarState>("car_state", 10);
  if (publish_clock_) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  if (publish_odometry_) {
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
  }
  if (publish_scans_) {
    track_scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("track_scan", 10);
    focus_scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("focus_scan", 10);
  }
  if (launch_races_ && publish_track_) track_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("track_markers", 1, true);
  command_sub_ = nh_.subscribe("car_command", 10, &TorcsBridge::onCommand, this, ros::TransportHints().tcpNoDelay());
  restart_srv_ = nh_.advertiseService("restart_race", &TorcsBridge::onRestart, this);
  updater_.setHardwareIDf("scr:%s:%d", client_config_.server_address.c_str(), client_config_.server_port);
  updater_.add("SCR link", this, &TorcsBridge::diagnose);
  diagnostics_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.update(); });
  ROS_INFO("torcs_bridge: SCR server %s:%d, %s%s", client_config_.server_address.c_str(), client_config_.server_port,
           sync_ ? "synchronous" : "answer window", launch_races_ ? (", racing on " + race_config_.track).c_str() : "");
}

TorcsBridge::~TorcsBridge() {
  if (!race_config_.borders_file.empty()) std::remove(race_config_.borders_file.c_str());
}

void TorcsBridge::publishTrack() {
  if (!track_pub_ || !races_) return;
  const std::string track = races_->race().config().track;
  if (track == track_shown_) return;
  try {
    track_pub_.publish(trackMarkers(readTrackBorders(race_config_.borders_file), frames_));
    track_shown_ = track;
    ROS_INFO("torcs_bridge: the markers of %s published on %s", track.c_str(), track_pub_.getTopic().c_str());
  } catch (const std::runtime_error& e) {
    ROS_WARN_THROTTLE(60.0, "torcs_bridge: no track markers for %s: %s", track.c_str(), e.what());
  }
}

void TorcsBridge::onCommand(const CarCommand::ConstPtr& command) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!std::isfinite(command->steer) || !std::isfinite(command->throttle) || !std::isfinite(command->brake)) {
      ++counters_.invalid_commands;
      ROS_ERROR_THROTTLE(1.0, "torcs_bridge: refused %lu car_commands with NaN or infinite fields",
                         static_cast<unsigned long>(counters_.invalid_commands));
      return;
    }
    if (command->race != race_number_) {
      ++counters_.stale_commands;
      return;
    }
    newest_ = *command;
    have_command_ = true;
  }
  changed_.notify_all();
}

bool TorcsBridge::onRestart(RestartRace::Request& request, RestartRace::Response& response) {
  if (!request.track.empty() && !launch_races_) {
    response.success = false;
    response.message = "this bridge does not launch races, so it cannot change the track";
    return true;
  }
  if (!request.track.empty() && !torcsTrackInstalled(request.track)) {
    // Refused here: queued, it would make the link thread restart a failing race forever.
    response.success = false;
    response.message = "no track '" + request.track + "' under " + kTorcsTrackDir;
    return true;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t mine = ++restart_requests_;
  restart_track_ = request.track;
  changed_.notify_all();
  const bool started = changed_.wait_for(lock, std::chrono::duration<double>(identify_timeout_s_ + 15.0), [&] {
    return !ros::ok() || (restarts_served_ >= mine && identified_);
  });
  response.success = started && ros::ok();
  response.race = race_number_;
  response.message = response.success ? "race " + std::to_string(race_number_) + " identified" : "no new race identified";
  return true;
}

void TorcsBridge::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  const BridgeCounters& c = counters_;
  const double silent_s = (ros::WallTime::now() - last_packet_).toSec();
  if (!identified_) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "not identified with the SCR server");
  } else if (silent_s > 2.0) {
    status.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "no packet for %.1f s", silent_s);
  } else if (c.link.bad_packets + c.link.foreign_packets + c.late_commands > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "driving; bad, foreign or late packets seen");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "driving");
  }
  status.add("race", race_number_);
  const ros::WallTime now = ros::WallTime::now();
  const double period = last_report_.isZero() ? 0.0 : (now - last_report_).toSec();
  status.addf("packets per second", "%.0f",
              period > 0.0 ? static_cast<double>(c.link.sensor_packets - packets_at_last_report_) / period : 0.0);
  packets_at_last_report_ = c.link.sensor_packets;
  last_report_ = now;
  status.addf("packet to command p50 (us)", "%.0f", latency_.quantileUs(0.5));
  status.addf("packet to command p99 (us)", "%.0f", latency_.quantileUs(0.99));
  status.add("sensor packets", c.link.sensor_packets);
  status.add("commands sent", c.commands_sent);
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

void TorcsBridge::snapshotCounters() {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_.link = linkCounters();
}

bool TorcsBridge::connect() {
  std::string track;
  uint64_t serving;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    identified_ = false;
    track = restart_track_;
    serving = restart_requests_;
  }
  if (races_) {
    if (!track.empty()) races_->setTrack(track);
    races_->next();
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.races_started;
  }
  // Identify in short rounds, to notice a shutdown and a race that died while starting.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(identify_timeout_s_);
  while (ros::ok()) {
    if (client().identify(0.5)) break;
    snapshotCounters();
    if (races_ && !races_->race().running()) {
      ROS_ERROR("torcs_bridge: the TORCS race ended before it identified; starting another");
      races_->restartActive();
    }
    if (ros::WallTime::now() > deadline) {
      ROS_ERROR_THROTTLE(30.0, "torcs_bridge: no SCR server identified on %s:%d for %.0f s; still trying",
                         client_config_.server_address.c_str(), client_config_.server_port, identify_timeout_s_);
    }
  }
  if (!ros::ok()) return false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++race_number_;
    identified_ = true;
    restarts_served_ = serving;
    have_command_ = false;
    last_packet_ = ros::WallTime::now();
    counters_.link = linkCounters();
  }
  changed_.notify_all();
  ROS_INFO("torcs_bridge: race %u identified", race_number_);
  publishTrack();
  if (races_) races_->startSpare();
  return true;
}

void TorcsBridge::publishState(const ScrSensors& sensors, uint32_t step) {
  // The simulated clock runs on across races: each race's time is added to where the last ended.
  // Servers without our simTime extension are taken to call every 0.02 s.
  // TORCS's clock starts negative (the grid before the start signal): count from the first packet.
  const double race_time = sensors.has_sim_time ? sensors.sim_time : static_cast<double>(step) * kTickSeconds;
  if (step == 0) {
    clock_base_ = last_stamp_s_ + kTickSeconds;
    race_origin_ = race_time;
  }
  double stamp_s = clock_base_ + (race_time - race_origin_);
  // A server clock that runs backwards or leaves ROS time's range (ros::Time throws there) must
  // not take the bridge down: the clock goes on by one tick and the packet's time is counted.
  if (!(stamp_s >= last_stamp_s_ && stamp_s < kMaxStampSeconds)) {
    stamp_s = std::min(last_stamp_s_ + kTickSeconds, kMaxStampSeconds);
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.bad_times;
  }
  last_stamp_s_ = stamp_s;
  const ros::Time stamp = ros::Time().fromSec(last_stamp_s_);
  state_.header.stamp = stamp;
  state_.header.frame_id = frames_.base;
  state_.race = race_number_;
  state_.step = step;
  toMessage(sensors, state_);
  if (publish_clock_) {
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    clock_pub_.publish(clock);
  }
  state_pub_.publish(state_);
  publishViews();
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
    odom_pub_.publish(toOdometry(state_, frames_, yaw_rate));
    tf_broadcaster_->sendTransform(toTransform(state_, frames_));
  }
  if (publish_scans_) {
    track_scan_pub_.publish(track_rays_->scan(state_.track.data(), state_.header, kScrRayRange));
    focus_scan_pub_.publish(focus_rays_->scan(state_.focus.data(), state_.header, kScrRayRange));
  }
}

TorcsBridge::Answered TorcsBridge::answer(const ScrSensors& sensors, uint32_t step,
                                          std::chrono::steady_clock::time_point arrived) {
  const auto deadline = arrived + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(sync_ ? command_timeout_s_ : window_s_));
  std::unique_lock<std::mutex> lock(mutex_);
  // Only the command answering this very packet is taken: an older one would steer by a state
  // the car has left.
  const auto answered = [&] { return restartPending() || !ros::ok() || (have_command_ && newest_.step == step); };
  bool got = false;
  while (!got && std::chrono::steady_clock::now() < deadline) {
    got = changed_.wait_until(lock, std::min(deadline, std::chrono::steady_clock::now() + std::chrono::milliseconds(100)),
                              answered);
    // A state published before its subscriber's connection was up is lost: publish it again
    // (every 100 ms while waiting in sync mode; subscribers tell repeats by race and step).
    if (!got && sync_) state_pub_.publish(state_);
  }
  if (restartPending() || !ros::ok()) return Answered::kInterrupted;
  if (!got) {
    ++counters_.late_commands;
    if (!sync_) return Answered::kLate;  // the server drives on with the previous command
    // A synchronous server waits for us; after command_timeout the car goes on with the last
    // command, so an absent driver does not freeze the simulation.
    lock.unlock();
    ROS_WARN_THROTTLE(5.0, "torcs_bridge: no car_command for step %u within %.1f s; repeating the last one", step,
                      command_timeout_s_);
    client().send(last_command_);
    return Answered::kLate;
  }
  last_command_ = ScrCommand{};
  last_command_.steer = std::clamp(newest_.steer, -1.0, 1.0);
  last_command_.accel = std::clamp(newest_.throttle, 0.0, 1.0);
  last_command_.brake = std::clamp(newest_.brake, 0.0, 1.0);
  last_command_.gear = automaticGear(sensors.speed_x);
  ++counters_.commands_sent;
  lock.unlock();
  client().send(last_command_);
  const double latency = std::chrono::duration<double>(std::chrono::steady_clock::now() - arrived).count();
  std::lock_guard<std::mutex> relock(mutex_);
  latency_.add(latency);
  return Answered::kSent;
}

void TorcsBridge::drive() {
  ScrSensors sensors;
  for (uint32_t step = 0; ros::ok();) {
    const ScrClientEvent event = client().receive(0.5, sensors);
    const auto arrived = std::chrono::steady_clock::now();
    snapshotCounters();
    if (event == ScrClientEvent::kRestart || event == ScrClientEvent::kShutdown) {
      ROS_INFO("torcs_bridge: race %u %s by the server", race_number_, event == ScrClientEvent::kRestart ? "restarted" : "shut down");
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (restartPending()) return;
    }
    if (event == ScrClientEvent::kTimeout) {
      if (races_ && !races_->race().running()) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++counters_.simulator_deaths;
        ROS_WARN("torcs_bridge: the TORCS race of race %u ended; starting another", race_number_);
        return;
      }
      continue;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_packet_ = ros::WallTime::now();
    }
    publishState(sensors, step);
    if (answer(sensors, step, arrived) == Answered::kInterrupted) return;
    ++step;
  }
}

int TorcsBridge::run() {
  ros::AsyncSpinner spinner(2);  // commands and the restart service arrive while the link waits
  spinner.start();
  while (ros::ok()) {
    bool restart_asked;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      restart_asked = restartPending();
    }
    // Without our own races a restart is the server's job: ask it (meta = 1), then identify again.
    if (restart_asked && !launch_races_ && race_number_ > 0) {
      ScrCommand restart;
      restart.meta = true;
      client().send(restart);
    }
    if (!connect()) break;
    drive();
  }
  if (races_) races_->stopAll();
  return 0;
}

}  // namespace nodes
}  // namespace bamddpg
