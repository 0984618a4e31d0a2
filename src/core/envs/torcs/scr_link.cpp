#include "bamddpg/envs/torcs/scr_link.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "bamddpg/envs/torcs/torcs_task.h"

namespace bamddpg {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kTickSeconds = 0.02;       // TORCS calls its robots every 20 ms of simulated time
constexpr double kMaxStampSeconds = 4.0e9;  // below ros::Time's 2^32 s
constexpr double kPollSeconds = 0.5;        // how often the waits look at stop() and keepRunning()

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

void ScrLinkConfig::validate() const {
  client.validate();
  if (!(answer_window_s > 0.0)) throw std::invalid_argument("scr link: answer_window_s must be > 0");
  if (!(command_timeout_s > 0.0)) throw std::invalid_argument("scr link: command_timeout_s must be > 0");
  if (!(identify_timeout_s > 0.0)) throw std::invalid_argument("scr link: identify_timeout_s must be > 0");
  if (!launch_races) return;
  race.validate();
  if (race.port != client.server_port) throw std::invalid_argument("scr link: race.port must be client.server_port");
  if (spare_port < 0 || spare_port > 65535 || spare_port == race.port) {
    throw std::invalid_argument("scr link: spare_port must be 0 or a UDP port other than the race's");
  }
}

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

double ScrRaceClock::stamp(const ScrSensors& sensors, uint32_t step, bool& refused) {
  const double race_time = sensors.has_sim_time ? sensors.sim_time : static_cast<double>(step) * kTickSeconds;
  if (step == 0) {
    base_ = last_ + kTickSeconds;
    origin_ = race_time;
  }
  double stamp_s = base_ + (race_time - origin_);
  refused = !(stamp_s >= last_ && stamp_s < kMaxStampSeconds);
  if (refused) stamp_s = std::min(last_ + kTickSeconds, kMaxStampSeconds);
  last_ = stamp_s;
  return stamp_s;
}

ScrLink::ScrLink(const ScrLinkConfig& config) : config_((config.validate(), config)) {
  if (config_.launch_races) {
    races_ = std::make_unique<TorcsRaceRotation>(config_.race, config_.spare_port, config_.client);
  } else {
    client_ = std::make_unique<ScrClient>(config_.client);
  }
  last_packet_ = Clock::now();
}

ScrLink::~ScrLink() { stop(); }

void ScrLink::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
}

CommandVerdict ScrLink::offerCommand(const DriveCommand& command) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!std::isfinite(command.steer) || !std::isfinite(command.throttle) || !std::isfinite(command.brake) ||
        !command.gearbox.valid()) {
      ++counters_.invalid_commands;
      return CommandVerdict::kInvalid;
    }
    if (command.race != race_number_) {
      ++counters_.stale_commands;
      return CommandVerdict::kStale;
    }
    newest_ = command;
    have_command_ = true;
  }
  changed_.notify_all();
  return CommandVerdict::kTaken;
}

RestartOutcome ScrLink::requestRestart(const std::string& track, double timeout_s, const std::string& next_track) {
  RestartOutcome outcome;
  if ((!track.empty() || !next_track.empty()) && !config_.launch_races) {
    outcome.message = "this bridge does not launch races, so it cannot change the track";
    return outcome;
  }
  for (const std::string& wanted : {track, next_track}) {
    if (!wanted.empty() && !torcsTrackInstalled(wanted)) {
      // Refused here: queued, it would make the link thread restart a failing race forever.
      outcome.message = "no track '" + wanted + "' under " + kTorcsTrackDir;
      return outcome;
    }
  }
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t mine = ++restart_requests_;
  restart_track_ = track;
  restart_next_track_ = next_track;
  changed_.notify_all();
  const bool served = changed_.wait_for(lock, seconds(timeout_s),
                                        [&] { return stopping_ || (restarts_served_ >= mine && identified_); });
  outcome.success = served && !stopping_;
  outcome.race = race_number_;
  outcome.message = outcome.success ? "race " + std::to_string(race_number_) + " identified"
                    : stopping_     ? "the bridge is shutting down"
                                    : "no new race identified";
  return outcome;
}

ScrLinkStatus ScrLink::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ScrLinkStatus s;
  s.counters = counters_;
  s.race = race_number_;
  s.identified = identified_;
  s.failed_starts = failed_starts_;
  s.silent_s = secondsSince(last_packet_);
  s.latency_p50_us = latency_.quantileUs(0.5);
  s.latency_p99_us = latency_.quantileUs(0.99);
  return s;
}

void ScrLink::snapshotCounters() {
  const ScrClientCounters link = linkCounters();
  std::lock_guard<std::mutex> lock(mutex_);
  counters_.link = link;
}

void ScrLink::logThrottled(ScrLinkObserver& observer, Clock::time_point& last, double every_s, ScrLinkLogLevel level,
                           const std::string& text) {
  const Clock::time_point now = Clock::now();
  if (last != Clock::time_point{} && now - last < seconds(every_s)) return;
  last = now;
  observer.onLog(level, text);
}

void ScrLink::restartFailedRace(ScrLinkObserver& observer, int failed_starts) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    failed_starts_ = failed_starts;
  }
  if (failed_starts < kScrLinkFailedStartsReported) {
    observer.onLog(ScrLinkLogLevel::kError, "the TORCS race ended before it identified; starting another");
  } else {
    // Races that keep ending at once (our robot ends a race whose port it cannot bind) are
    // reported as such and retried every few seconds, not every half second for good.
    logThrottled(observer, last_identify_log_, 30.0, ScrLinkLogLevel::kError,
                 std::to_string(failed_starts) + " TORCS races in a row on port " + std::to_string(config_.race.port) +
                     " ended before they identified: does another program hold that UDP port? still trying");
    for (int i = 0; i < 10 && going(observer); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  races_->restartActive();
}

bool ScrLink::connect(ScrLinkObserver& observer) {
  std::string track, next_track;
  uint64_t serving;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    identified_ = false;
    track = restart_track_;
    next_track = restart_next_track_;
    serving = restart_requests_;
  }
  if (races_) {
    if (!track.empty()) races_->setTrack(track);
    races_->setSpareTrack(next_track);
    races_->next();
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.races_started;
  }
  // Identify in short rounds, to notice a stop and a race that died while starting.
  const Clock::time_point deadline = Clock::now() + seconds(config_.identify_timeout_s);
  int failed_starts = 0;
  while (going(observer)) {
    if (client().identify(kPollSeconds)) break;
    snapshotCounters();
    if (races_ && !races_->race().running()) restartFailedRace(observer, ++failed_starts);
    if (Clock::now() > deadline) {
      logThrottled(observer, last_identify_log_, 30.0, ScrLinkLogLevel::kError,
                   "no SCR server identified on " + config_.client.server_address + ":" +
                       std::to_string(config_.client.server_port) + " for " +
                       std::to_string(static_cast<int>(config_.identify_timeout_s)) + " s; still trying");
    }
  }
  if (!going(observer)) return false;
  uint32_t race;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    race = ++race_number_;
    identified_ = true;
    failed_starts_ = 0;
    restarts_served_ = serving;
    have_command_ = false;
    last_packet_ = Clock::now();
    counters_.link = linkCounters();
  }
  changed_.notify_all();
  observer.onLog(ScrLinkLogLevel::kInfo, "race " + std::to_string(race) + " identified");
  observer.onIdentified(race, races_ ? races_->config().track : std::string());
  if (races_) races_->startSpare();
  return true;
}

ScrLink::Answered ScrLink::answer(ScrLinkObserver& observer, const ScrSensors& sensors, uint32_t step,
                                  Clock::time_point arrived, uint32_t& server_holds) {
  server_holds = 0;
  const Clock::time_point deadline =
      arrived + seconds(config_.sync ? config_.command_timeout_s : config_.answer_window_s);
  std::unique_lock<std::mutex> lock(mutex_);
  // Only the command answering this very packet is taken, or one that said to hold for it: any
  // other older one would steer by a state the car has left.
  const auto covers = [&] {
    return have_command_ && newest_.step <= step && step <= uint64_t{newest_.step} + newest_.hold;
  };
  const auto answered = [&] { return restartPending() || stopping_ || covers(); };
  bool got = false;
  while (!got && Clock::now() < deadline && observer.keepRunning()) {
    got = changed_.wait_until(lock, std::min(deadline, Clock::now() + std::chrono::milliseconds(100)), answered);
    if (!got && config_.sync) {
      lock.unlock();
      observer.onRepeat();
      lock.lock();
    }
  }
  if (restartPending() || stopping_ || !observer.keepRunning()) return Answered::kInterrupted;
  if (!got) {
    ++counters_.late_commands;
    if (!config_.sync) return Answered::kLate;  // the server drives on with the previous command
    // A synchronous server waits for us; after command_timeout the car goes on with the last
    // command, so an absent driver does not freeze the simulation.
    lock.unlock();
    logThrottled(observer, last_late_log_, 5.0, ScrLinkLogLevel::kWarn,
                 "no car_command for step " + std::to_string(step) + " within " +
                     std::to_string(config_.command_timeout_s) + " s; repeating the last one");
    ScrCommand repeated = last_command_;
    repeated.hold = 0;  // the link answers the next packet itself again
    client().send(repeated);
    return Answered::kLate;
  }
  last_command_ = ScrCommand{};
  last_command_.steer = std::clamp(newest_.steer, -1.0, 1.0);
  last_command_.accel = std::clamp(newest_.throttle, 0.0, 1.0);
  last_command_.brake = std::clamp(newest_.brake, 0.0, 1.0);
  last_command_.gear = newest_.gearbox.gear(sensors.speed_x, sensors.gear);
  if (config_.server_holds) {
    // Our robot module drives the held packets itself, each with the gear this link would
    // give it, without waiting for an answer: the race runs on instead of waiting a round trip
    // per tick. A server of another kind ignores the key, so there the link answers them.
    const uint32_t left = newest_.step + newest_.hold - step;  // covers(): not negative
    last_command_.hold = static_cast<int>(std::min<uint32_t>(left, kScrMaxHold));
    server_holds = static_cast<uint32_t>(last_command_.hold);
    last_command_.gearbox = newest_.gearbox;
  }
  ++counters_.commands_sent;
  if (newest_.step != step) ++counters_.held_commands;
  lock.unlock();
  client().send(last_command_);
  const double latency = secondsSince(arrived);
  std::lock_guard<std::mutex> relock(mutex_);
  latency_.add(latency);
  return Answered::kSent;
}

bool ScrLink::heldByLink(uint32_t step) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return have_command_ && newest_.step < step && step <= uint64_t{newest_.step} + newest_.hold;
}

void ScrLink::drive(ScrLinkObserver& observer) {
  ScrSensors sensors;
  uint32_t server_holds = 0;  // the next packets the server drives alone: no answer is read for them
  for (uint32_t step = 0; going(observer);) {
    const ScrClientEvent event = client().receive(kPollSeconds, sensors);
    const Clock::time_point arrived = Clock::now();
    snapshotCounters();
    uint32_t race;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      race = race_number_;
    }
    if (event == ScrClientEvent::kRestart || event == ScrClientEvent::kShutdown) {
      observer.onLog(ScrLinkLogLevel::kInfo, "race " + std::to_string(race) +
                                                 (event == ScrClientEvent::kRestart ? " restarted" : " shut down") +
                                                 " by the server");
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (restartPending()) return;
    }
    if (event == ScrClientEvent::kTimeout) {
      if (races_ && !races_->race().running()) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ++counters_.simulator_deaths;
        }
        observer.onLog(ScrLinkLogLevel::kWarn,
                       "the TORCS race of race " + std::to_string(race) + " ended; starting another");
        return;
      }
      continue;
    }
    bool refused = false;
    const double stamp_s = clock_.stamp(sensors, step, refused);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_packet_ = arrived;
      if (refused) ++counters_.bad_times;
    }
    const bool held = server_holds > 0 || heldByLink(step);
    observer.onSensors(sensors, race, step, stamp_s);
    if (!held) observer.onCommandAwaited(race, step);
    if (server_holds > 0) {
      --server_holds;
      std::lock_guard<std::mutex> lock(mutex_);
      ++counters_.held_commands;
    } else if (answer(observer, sensors, step, arrived, server_holds) == Answered::kInterrupted) {
      return;
    }
    ++step;
  }
}

void ScrLink::run(ScrLinkObserver& observer) {
  while (going(observer)) {
    bool restart_asked;
    uint32_t race;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      restart_asked = restartPending();
      race = race_number_;
    }
    // Without our own races a restart is the server's job: ask it (meta = 1), then identify again.
    if (restart_asked && !races_ && race > 0) {
      ScrCommand restart;
      restart.meta = true;
      client().send(restart);
    }
    if (!connect(observer)) break;
    drive(observer);
    uint32_t ended;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ended = race_number_;
    }
    observer.onRaceEnd(ended);
  }
  if (races_) races_->stopAll();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;  // run() is not restartable: a request now could never be served
  }
  changed_.notify_all();
}

}  // namespace bamddpg
