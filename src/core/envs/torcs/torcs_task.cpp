#include "bamddpg/envs/torcs/torcs_task.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace bamddpg {

namespace {
constexpr double kSpeedScale = 300.0 / kKmhPerMs;  // m/s: speeds are observed as a share of 300 km/h
}  // namespace

void torcsObservation(const ScrSensors& s, Scalar* state) {
  int k = 0;
  state[k++] = static_cast<Scalar>(s.angle / M_PI);
  for (double edge : s.track) state[k++] = static_cast<Scalar>(edge / 200.0);
  state[k++] = static_cast<Scalar>(s.track_pos);
  state[k++] = static_cast<Scalar>(s.speed_x / kSpeedScale);
  state[k++] = static_cast<Scalar>(s.speed_y / kSpeedScale);
  state[k++] = static_cast<Scalar>(s.speed_z / kSpeedScale);
  for (double w : s.wheel_spin_vel) state[k++] = static_cast<Scalar>(w / 100.0);
  state[k++] = static_cast<Scalar>(s.rpm / 10000.0);
}

void torcsObservation(const TorcsTaskConfig& config, const ScrSensors& sensors, const Scalar* previous_action,
                      Scalar* state) {
  torcsObservation(sensors, state);
  if (config.observe_previous_action)
    std::copy(previous_action, previous_action + kTorcsActionSize, state + kTorcsStateSize);
}

int TorcsTaskConfig::stateSize() const { return kTorcsStateSize + (observe_previous_action ? kTorcsActionSize : 0); }

const char* torcsRewardKindName(TorcsRewardKind kind) {
  switch (kind) {
    case TorcsRewardKind::kEq14:
      return "eq14";
    case TorcsRewardKind::kProgress:
      return "progress";
    case TorcsRewardKind::kDistance:
      return "distance";
  }
  return "unknown";
}

TorcsRewardKind torcsRewardKindFromName(const std::string& name) {
  if (name == "eq14") return TorcsRewardKind::kEq14;
  if (name == "progress") return TorcsRewardKind::kProgress;
  if (name == "distance") return TorcsRewardKind::kDistance;
  throw std::invalid_argument("torcs reward '" + name + "' is none of eq14, progress and distance");
}

void TorcsRewardConfig::validate() const {
  if (!(center_penalty >= 0.0) || !std::isfinite(center_penalty)) {
    throw std::invalid_argument("torcs reward: center_penalty must be a finite number >= 0");
  }
  if (!(alpha > 0.0)) throw std::invalid_argument("torcs reward: alpha must be > 0");
  if (!(turn_distance > 0.0 && look_ahead > 0.0)) throw std::invalid_argument("torcs reward: distances must be > 0");
  if (ahead_sensor < 0 || ahead_sensor >= kScrTrackSensors) {
    throw std::invalid_argument("torcs reward: ahead_sensor must be a track sensor index 0..18");
  }
}

namespace {

// distRaced moves at most about 2 m per tick at any speed a car reaches; a larger step is TORCS
// renumbering the lap (crossing the line backwards), not distance driven, and pays nothing.
constexpr double kMaxTickDistance = 10.0;           // m
constexpr double kKmhPerMetrePerTick = 3.6 / 0.02;  // m per nominal tick -> km/h

double tickDistance(const ScrSensors& previous, const ScrSensors& s) {
  const double moved = s.dist_raced - previous.dist_raced;
  return std::abs(moved) <= kMaxTickDistance ? moved : 0.0;
}

}  // namespace

double torcsReward(const ScrSensors& previous, const ScrSensors& s, const TorcsRewardConfig& c) {
  if (c.kind == TorcsRewardKind::kEq14) return torcsEq14Reward(s, c);
  const double v = s.speed_x * kKmhPerMs;
  const double pay =
      c.kind == TorcsRewardKind::kProgress ? v * std::cos(s.angle) : tickDistance(previous, s) * kKmhPerMetrePerTick;
  return pay - c.center_penalty * v * std::abs(s.track_pos);
}

double torcsEq14Reward(const ScrSensors& s, const TorcsRewardConfig& c) {
  const double v = s.speed_x * kKmhPerMs;  // eq. 14's alpha and beta are in km/h
  const double phi = s.angle;
  const double d1 = std::abs(s.track[static_cast<size_t>(c.ahead_sensor)]);
  const double d2 = s.track_pos;
  const double speed_term = d1 <= c.turn_distance ? v * (1.0 + c.beta - v) / c.alpha : v;
  const double look_ahead_term = d1 <= c.look_ahead ? d1 / c.look_ahead : 1.0;
  return speed_term * std::cos(phi) * (1.0 - std::abs(std::sin(phi))) * (1.0 - std::abs(d2)) * look_ahead_term;
}

const char* torcsEpisodeEndName(TorcsEpisodeEnd end) {
  switch (end) {
    case TorcsEpisodeEnd::kRunning:
      return "running";
    case TorcsEpisodeEnd::kOffTrack:
      return "off track";
    case TorcsEpisodeEnd::kBackwards:
      return "running backwards";
    case TorcsEpisodeEnd::kNoProgress:
      return "no progress";
    case TorcsEpisodeEnd::kStepLimit:
      return "step limit";
    case TorcsEpisodeEnd::kLapComplete:
      return "lap complete";
    case TorcsEpisodeEnd::kBadSensors:
      return "sensors not finite";
  }
  return "unknown";
}

void TorcsEpisodeConfig::validate() const {
  if (max_steps < 1) throw std::invalid_argument("torcs episode: max_steps must be >= 1");
  if (no_progress_steps < 1) throw std::invalid_argument("torcs episode: no_progress_steps must be >= 1");
  if (!(min_progress >= 0.0)) throw std::invalid_argument("torcs episode: min_progress must be >= 0");
  if (lap_limit < 0) throw std::invalid_argument("torcs episode: lap_limit must be >= 0");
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
  first_lap_time_ = 0.0;
  best_lap_time_ = 0.0;
  raced_.assign(static_cast<size_t>(config_.no_progress_steps), 0.0);
}

TorcsEpisodeEnd TorcsEpisodeJudge::judge(const ScrSensors& s) {
  ++steps_;
  // A new lastLapTime means the car crossed the line: a lap is complete.
  if (s.last_lap_time > 0.0 && s.last_lap_time != last_lap_time_) {
    last_lap_time_ = s.last_lap_time;
    if (laps_ == 0) first_lap_time_ = s.last_lap_time;
    if (laps_ == 0 || s.last_lap_time < best_lap_time_) best_lap_time_ = s.last_lap_time;
    ++laps_;
    if (config_.lap_limit > 0 && laps_ >= config_.lap_limit) return TorcsEpisodeEnd::kLapComplete;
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

void TorcsTaskConfig::validate() const {
  reward.validate();
  episode.validate();
  gearbox.validate();
  if (action_repeat < 1) throw std::invalid_argument("torcs task: action_repeat must be >= 1");
  // The judge counts ticks: the limits times the repeat must stay ints.
  const long long ticks =
      static_cast<long long>(std::max(episode.max_steps, episode.no_progress_steps)) * action_repeat;
  if (ticks > std::numeric_limits<int>::max()) {
    throw std::invalid_argument("torcs task: max_steps and no_progress_steps times action_repeat must be at most " +
                                std::to_string(std::numeric_limits<int>::max()) + " ticks");
  }
  if (!(reward_scale > 0.0) || !std::isfinite(reward_scale)) {
    throw std::invalid_argument("torcs task: reward_scale must be a finite number > 0");
  }
  if (!trackAnglesValid(track_angles)) {
    throw std::invalid_argument(
        "torcs task: track_angles must be 19 angles ascending in [-90, 90] degrees, the middle one 0");
  }
}

bool trackAnglesValid(const std::array<double, kScrTrackSensors>& angles_deg) {
  for (size_t i = 0; i < angles_deg.size(); ++i) {
    if (!(angles_deg[i] >= -90.0 && angles_deg[i] <= 90.0)) return false;
    if (i > 0 && !(angles_deg[i] > angles_deg[i - 1])) return false;
  }
  return angles_deg[kScrTrackSensors / 2] == 0.0;
}

namespace {

// The judge sees every tick; the configured limits are in control steps.
TorcsEpisodeConfig perTick(TorcsEpisodeConfig episode, int action_repeat) {
  episode.max_steps *= action_repeat;
  episode.no_progress_steps *= action_repeat;
  return episode;
}

}  // namespace

TorcsTask::TorcsTask(const TorcsTaskConfig& config)
    : config_((config.validate(), config)), judge_(perTick(config.episode, config.action_repeat)) {}

bool torcsSensorsFinite(const ScrSensors& s) {
  const auto finite = [](const auto& values) {
    return std::all_of(std::begin(values), std::end(values), [](double v) { return std::isfinite(v); });
  };
  return std::isfinite(s.angle) && std::isfinite(s.track_pos) && std::isfinite(s.speed_x) && std::isfinite(s.speed_y) &&
         std::isfinite(s.speed_z) && std::isfinite(s.rpm) && std::isfinite(s.dist_raced) &&
         std::isfinite(s.cur_lap_time) && std::isfinite(s.last_lap_time) && finite(s.track) && finite(s.wheel_spin_vel);
}

void TorcsTask::begin(const ScrSensors& first, Scalar* state) {
  if (!torcsSensorsFinite(first)) throw std::invalid_argument("torcs task: the race's first sensors are not finite");
  judge_.reset();
  sensors_ = first;
  end_ = TorcsEpisodeEnd::kRunning;
  ticks_ = 0;
  reward_ = 0.0;
  result_ = StepResult{};
  std::fill(std::begin(held_), std::end(held_), Scalar(0));
  torcsObservation(config_, sensors_, held_, state);
}

ScrCommand TorcsTask::command(const Scalar* action) {
  for (int i = 0; i < kTorcsActionSize; ++i) {
    if (!std::isfinite(action[i])) throw std::invalid_argument("torcs task: action is not finite");
  }
  std::copy(action, action + kTorcsActionSize, held_);
  return torcsCommand(action, sensors_.speed_x, config_.pedals, config_.gearbox, sensors_.gear);
}

bool TorcsTask::tick(const ScrSensors& sensors) {
  if (!torcsSensorsFinite(sensors)) {
    // The last finite state stays the step's next state; the step ends there as a truncation.
    end_ = TorcsEpisodeEnd::kBadSensors;
    ++ticks_;
    result_.terminal = false;
    result_.success = false;
    result_.truncated = true;
    return true;
  }
  reward_ += torcsReward(sensors_, sensors, config_.reward);
  sensors_ = sensors;
  ++ticks_;
  end_ = judge_.judge(sensors_);
  // A car that stopped making progress failed like one that left the track: no value beyond. As a
  // mere truncation, the critic's guess for standing still (never paid, only bootstrapped) could
  // grow until standing still looked best; that is how members learnt to park on the grid.
  result_.terminal =
      end_ == TorcsEpisodeEnd::kOffTrack || end_ == TorcsEpisodeEnd::kBackwards || end_ == TorcsEpisodeEnd::kNoProgress;
  result_.success = end_ == TorcsEpisodeEnd::kLapComplete;
  result_.truncated = end_ == TorcsEpisodeEnd::kStepLimit || result_.success;
  return result_.done() || ticks_ >= config_.action_repeat;
}

void TorcsTask::cut() { result_.truncated = true; }

StepResult TorcsTask::finishStep(Scalar* next_state) {
  StepResult result = result_;
  result.reward = static_cast<Scalar>(reward_ * config_.reward_scale);
  ticks_ = 0;
  reward_ = 0.0;
  result_ = StepResult{};
  torcsObservation(config_, sensors_, held_, next_state);
  return result;
}

const char* brakeMappingName(BrakeMapping mapping) {
  return mapping == BrakeMapping::kAffine ? "affine" : "positive_part";
}

BrakeMapping brakeMappingFromName(const std::string& name) {
  if (name == "affine") return BrakeMapping::kAffine;
  if (name == "positive_part") return BrakeMapping::kPositivePart;
  throw std::invalid_argument("brake mapping '" + name + "' is neither affine nor positive_part");
}

const char* pedalsName(Pedals pedals) { return pedals == Pedals::kBoth ? "both" : "one_foot"; }

Pedals pedalsFromName(const std::string& name) {
  if (name == "both") return Pedals::kBoth;
  if (name == "one_foot") return Pedals::kOneFoot;
  throw std::invalid_argument("pedals '" + name + "' is neither both nor one_foot");
}

ScrCommand torcsCommand(const Scalar* action, double speed, const PedalMapping& pedals, const Gearbox& gearbox,
                        int gear) {
  ScrCommand c;
  c.steer = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
  c.accel = std::clamp((static_cast<double>(action[1]) + 1.0) / 2.0, 0.0, 1.0);
  const double b = static_cast<double>(action[2]);
  c.brake = std::clamp(pedals.brake == BrakeMapping::kAffine ? (b + 1.0) / 2.0 : b, 0.0, 1.0);
  if (pedals.pedals == Pedals::kOneFoot) {
    if (c.brake > c.accel) {
      c.accel = 0.0;
    } else {
      c.brake = 0.0;
    }
  }
  c.gear = gearbox.gear(speed, gear);
  c.gearbox = gearbox;
  return c;
}

ScrCommand followTrackAxis(const ScrSensors& s, double target_kmh) {
  constexpr double kFullLock = 0.366519;  // rad of steering at steer = 1
  ScrCommand c;
  c.steer = std::clamp((s.angle - 0.5 * s.track_pos) / kFullLock, -1.0, 1.0);
  const double error = target_kmh - s.speed_x * kKmhPerMs;
  c.accel = std::clamp(error / 20.0, 0.0, 1.0);
  c.brake = std::clamp(-error / 20.0, 0.0, 1.0);
  c.gear = automaticGear(s.speed_x);
  return c;
}

}  // namespace bamddpg
