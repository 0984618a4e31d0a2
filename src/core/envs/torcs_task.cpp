#include "bamddpg/envs/torcs_task.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bamddpg {

void torcsObservation(const ScrSensors& s, Scalar* state) {
  int k = 0;
  state[k++] = static_cast<Scalar>(s.angle / M_PI);
  for (double edge : s.track) state[k++] = static_cast<Scalar>(edge / 200.0);
  state[k++] = static_cast<Scalar>(s.track_pos);
  state[k++] = static_cast<Scalar>(s.speed_x / 300.0);
  state[k++] = static_cast<Scalar>(s.speed_y / 300.0);
  state[k++] = static_cast<Scalar>(s.speed_z / 300.0);
  for (double w : s.wheel_spin_vel) state[k++] = static_cast<Scalar>(w / 100.0);
  state[k++] = static_cast<Scalar>(s.rpm / 10000.0);
}

void TorcsRewardConfig::validate() const {
  if (!(alpha > 0.0)) throw std::invalid_argument("torcs reward: alpha must be > 0");
  if (!(turn_distance > 0.0 && look_ahead > 0.0)) throw std::invalid_argument("torcs reward: distances must be > 0");
  if (ahead_sensor < 0 || ahead_sensor >= kScrTrackSensors) {
    throw std::invalid_argument("torcs reward: ahead_sensor must be a track sensor index 0..18");
  }
}

double torcsReward(const ScrSensors& s, const TorcsRewardConfig& c) {
  const double v = s.speed_x;
  const double phi = s.angle;
  const double d1 = std::abs(s.track[static_cast<size_t>(c.ahead_sensor)]);
  const double d2 = s.track_pos;
  const double speed_term = d1 <= c.turn_distance ? v * (1.0 + c.beta - v) / c.alpha : v;
  const double look_ahead_term = d1 <= c.look_ahead ? d1 / c.look_ahead : 1.0;
  return speed_term * std::cos(phi) * (1.0 - std::abs(std::sin(phi))) * (1.0 - std::abs(d2)) * look_ahead_term;
}

const char* torcsEpisodeEndName(TorcsEpisodeEnd end) {
  switch (end) {
    case TorcsEpisodeEnd::kRunning: return "running";
    case TorcsEpisodeEnd::kOffTrack: return "off track";
    case TorcsEpisodeEnd::kBackwards: return "running backwards";
    case TorcsEpisodeEnd::kNoProgress: return "no progress";
    case TorcsEpisodeEnd::kStepLimit: return "step limit";
    case TorcsEpisodeEnd::kLapComplete: return "lap complete";
  }
  return "unknown";
}

void TorcsEpisodeConfig::validate() const {
  if (max_steps < 1) throw std::invalid_argument("torcs episode: max_steps must be >= 1");
  if (no_progress_steps < 1) throw std::invalid_argument("torcs episode: no_progress_steps must be >= 1");
  if (!(min_progress >= 0.0)) throw std::invalid_argument("torcs episode: min_progress must be >= 0");
}

TorcsEpisodeJudge::TorcsEpisodeJudge(const TorcsEpisodeConfig& config) : config_(config) {
  config_.validate();
  reset();
}

void TorcsEpisodeJudge::reset() {
  steps_ = 0;
  racing_steps_ = 0;
  laps_ = 0;
  last_lap_time_ = 0.0;
  raced_.assign(static_cast<size_t>(config_.no_progress_steps), 0.0);
}

TorcsEpisodeEnd TorcsEpisodeJudge::judge(const ScrSensors& s) {
  ++steps_;
  // A new lastLapTime means the car crossed the line: a lap is complete.
  if (s.last_lap_time > 0.0 && s.last_lap_time != last_lap_time_) {
    last_lap_time_ = s.last_lap_time;
    ++laps_;
    if (config_.end_on_lap) return TorcsEpisodeEnd::kLapComplete;
  }
  if (std::abs(s.track_pos) > 1.0) return TorcsEpisodeEnd::kOffTrack;
  if (std::cos(s.angle) < 0.0) return TorcsEpisodeEnd::kBackwards;
  // Progress counts from the start signal (the steps before it have a negative lap time and the
  // car stands on the grid): distRaced must grow by min_progress within every window of
  // no_progress_steps racing steps.
  if (s.cur_lap_time > 0.0) {
    const size_t window = raced_.size();
    if (racing_steps_ == 0) std::fill(raced_.begin(), raced_.end(), s.dist_raced);
    const size_t slot = static_cast<size_t>(racing_steps_) % window;
    const double window_start = raced_[slot];
    raced_[slot] = s.dist_raced;
    ++racing_steps_;
    if (racing_steps_ > config_.no_progress_steps && s.dist_raced - window_start < config_.min_progress) {
      return TorcsEpisodeEnd::kNoProgress;
    }
  }
  if (steps_ >= config_.max_steps) return TorcsEpisodeEnd::kStepLimit;
  return TorcsEpisodeEnd::kRunning;
}

int automaticGear(double speed_kmh) {
  static constexpr double kUp[] = {50, 80, 110, 140, 170};
  int gear = 1;
  for (double threshold : kUp) gear += speed_kmh > threshold ? 1 : 0;
  return gear;
}

ScrCommand torcsCommand(const Scalar* action, double speed_kmh) {
  ScrCommand c;
  c.steer = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
  c.accel = std::clamp((static_cast<double>(action[1]) + 1.0) / 2.0, 0.0, 1.0);
  c.brake = std::clamp((static_cast<double>(action[2]) + 1.0) / 2.0, 0.0, 1.0);
  c.gear = automaticGear(speed_kmh);
  return c;
}

ScrCommand followTrackAxis(const ScrSensors& s, double target_kmh) {
  constexpr double kFullLock = 0.366519;  // rad of steering at steer = 1
  ScrCommand c;
  c.steer = std::clamp((s.angle - 0.5 * s.track_pos) / kFullLock, -1.0, 1.0);
  const double error = target_kmh - s.speed_x;
  c.accel = std::clamp(error / 20.0, 0.0, 1.0);
  c.brake = std::clamp(-error / 20.0, 0.0, 1.0);
  c.gear = automaticGear(s.speed_x);
  return c;
}

}  // namespace bamddpg
