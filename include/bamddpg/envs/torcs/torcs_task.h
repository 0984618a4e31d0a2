// The TORCS driving task on top of SCR sensors: observation, reward (paper eq. 14), episode end,
// automatic gears and the mapping of the learned actions to a command.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "bamddpg/envs/environment.h"
#include "bamddpg/envs/torcs/scr_protocol.h"
#include "bamddpg/util/types.h"

namespace bamddpg {

// Observation, 29 values, each scaled to about [-1, 1]:
//   [0]      angle / pi
//   [1..19]  track edges / 200 (m; -1/200 off track)
//   [20]     trackPos
//   [21..23] speedX, speedY, speedZ as a share of 300 km/h
//   [24..27] wheelSpinVel / 100 (rad/s)
//   [28]     rpm / 10000
constexpr int kTorcsStateSize = 29;
void torcsObservation(const ScrSensors& sensors, Scalar* state);

// Actions (Table 3): [0] steer in [-1, 1]; [1] throttle and [2] brake, each mapped from the
// actor's [-1, 1] to [0, 1]. Gears are automatic.
constexpr int kTorcsActionSize = 3;

// How the actor's brake output b in [-1, 1] becomes the pedal in [0, 1].
//   kAffine: (b + 1) / 2, as the throttle. An actor output of 0, where a fresh actor starts and
//     where the pre-activation penalty pulls any output the critic is indifferent to (on the grid
//     before the start signal, say), is then half brake: a car that starts there never moves.
//   kPositivePart: max(b, 0). The same output of 0 is the brake released; the upper half of the
//     range still reaches full brake.
enum class BrakeMapping { kAffine, kPositivePart };
const char* brakeMappingName(BrakeMapping mapping);
// "affine" or "positive_part"; throws std::invalid_argument naming the value otherwise.
BrakeMapping brakeMappingFromName(const std::string& name);

// Whether both pedals can be pressed at once.
//   kBoth: each pedal as its output maps it: a car can brake with the throttle open, which drives
//     against the brake (the learned drivers do, at 0.3-0.6 of throttle: docs/racing.md).
//   kOneFoot: the larger pedal is pressed and the other released, as TORCS's robots drive (they
//     lift the throttle to brake): one decision, throttle or brake, from the two outputs. At a
//     tie the throttle stays, so a fresh actor (throttle 0.5, brake 0 as the positive part) moves.
enum class Pedals { kBoth, kOneFoot };
const char* pedalsName(Pedals pedals);
// "both" or "one_foot"; throws std::invalid_argument naming the value otherwise.
Pedals pedalsFromName(const std::string& name);

// How the actor's throttle and brake outputs become the pedals: a policy setting, as the gearbox.
struct PedalMapping {
  BrakeMapping brake = BrakeMapping::kAffine;
  Pedals pedals = Pedals::kBoth;
};

// kEq14: the paper's reward (below), which pays at most 90.5 km/h wherever the edge straight ahead
//   is nearer than 10 m and scales the pay down near turns: a cautious driver's.
// kProgress: the speed along the track axis, v cos(phi) in km/h, less center_penalty * v * |d2|.
//   No speed is capped: leaving the track (terminal) is what a too-fast turn costs. It pays the
//   same speed on every line through a turn, so the wider outside line, which allows more speed,
//   pays more than the shorter inside one.
// kDistance: the distance along the track's middle since the last tick (distRaced), as km/h over
//   the nominal 0.02 s tick (x 180), less the same center penalty: what a lap's time measures, so
//   the inside of a turn is paid for the track it covers, as a racing line needs.
enum class TorcsRewardKind { kEq14, kProgress, kDistance };
const char* torcsRewardKindName(TorcsRewardKind kind);
// "eq14", "progress" or "distance"; throws std::invalid_argument naming the value otherwise.
TorcsRewardKind torcsRewardKindFromName(const std::string& name);

struct TorcsRewardConfig {
  TorcsRewardKind kind = TorcsRewardKind::kEq14;
  double center_penalty = 0.0;  // kProgress and kDistance
  double alpha = 120.0;         // eq. 15 scale
  double beta = 180.0;          // eq. 15: best turn speed (1 + beta) / 2 km/h
  double turn_distance = 10.0;  // m: edge ahead closer than this means a turn (eq. 15)
  double look_ahead = 50.0;     // m: eq. 16 scales the reward below this distance
  int ahead_sensor = 9;         // index of the 0-degree track sensor (d1)
  void validate() const;
};

// Eq. 14 with v = speedX in km/h, phi = angle, d1 = the edge straight ahead, d2 = trackPos:
//   r = f(v) * cos(phi) * (1 - |sin(phi)|) * (1 - |d2|) * (|d1| / 50 if |d1| <= 50, else 1)
//   f(v) = v * (1 + beta - v) / alpha when |d1| <= 10 (a turn), else v.
// As printed, eq. 15 reads v (1 - |v - beta|) / alpha, which has a minimum, not a maximum, near
// 90 km/h; the text and Fig. 7 (maximum 90.5 km/h for alpha 120, beta 180) describe the parabola
// v (1 + beta - v) / alpha, whose vertex is (1 + beta) / 2 = 90.5. We use that one.
// The kind's reward for the tick that brought `sensors`, after `previous` (the tick before; only
// kDistance reads it). Evaluations always report eq. 14 (torcsEq14Reward) beside lap times.
double torcsReward(const ScrSensors& previous, const ScrSensors& sensors, const TorcsRewardConfig& config);
double torcsEq14Reward(const ScrSensors& sensors, const TorcsRewardConfig& config);

enum class TorcsEpisodeEnd { kRunning, kOffTrack, kBackwards, kNoProgress, kStepLimit, kLapComplete, kBadSensors };
const char* torcsEpisodeEndName(TorcsEpisodeEnd end);

struct TorcsEpisodeConfig {
  int max_steps = 5000;
  int no_progress_steps = 100;  // end when distRaced grew less than min_progress within this many
                                // steps after the start signal
  double min_progress = 2.0;    // m
  int lap_limit = 0;            // > 0: completing this many laps ends the episode (evaluations)
  void validate() const;
};

// Judges each step's sensors. Off track, running backwards and no progress are terminal (the car
// failed); the step limit is a truncation; a completed lap is a success.
class TorcsEpisodeJudge {
 public:
  explicit TorcsEpisodeJudge(const TorcsEpisodeConfig& config);
  void reset();
  TorcsEpisodeEnd judge(const ScrSensors& sensors);
  int steps() const { return steps_; }
  int laps() const { return laps_; }
  double firstLapTime() const { return first_lap_time_; }  // s of simulated time; 0 before a lap
  double bestLapTime() const { return best_lap_time_; }    // the fastest completed lap; 0 before one

 private:
  TorcsEpisodeConfig config_;
  int steps_ = 0;
  int racing_steps_ = 0;  // steps since the start signal
  int laps_ = 0;
  double last_lap_time_ = 0.0;
  double first_lap_time_ = 0.0;
  double best_lap_time_ = 0.0;
  std::vector<double> raced_;  // distRaced of the last no_progress_steps steps (ring)
};

struct TorcsTaskConfig {
  TorcsRewardConfig reward;
  TorcsEpisodeConfig episode;  // its limits count control steps, not ticks
  // Simulator ticks (0.02 s each) one action is held for: the control period is 0.02 * action_repeat
  // s. Fewer, longer steps mean fewer updates per simulated second, which is what makes training
  // affordable in wall time.
  int action_repeat = 1;
  // The step reward is the sum of eq. 14 over the step's ticks times this. Learning wants rewards
  // of order 1 (eq. 14 is about the speed in km/h per tick); evaluation reports eq. 14 unscaled.
  double reward_scale = 1.0;
  PedalMapping pedals;
  Gearbox gearbox;
  // The observation ends with the action held in the step before (the actor's [-1, 1]; 0 at an
  // episode's start): kTorcsStateSize + kTorcsActionSize values. The sensors alone do not say
  // how hard the car brakes or steers already, which a brake that builds up over a few steps needs.
  bool observe_previous_action = false;
  // The directions of the 19 track-edge sensors the client asks the server for (SCR's init),
  // degrees, ascending in [-90, 90]; the middle one (index 9) looks straight ahead, as eq. 14's
  // d1 and the policy's symmetry expect. Part of the policy: an actor reads track[k] as the edge
  // along angle k, so a bridge must ask for the angles the policy trained with.
  std::array<double, kScrTrackSensors> track_angles = defaultScrTrackAngles();
  int stateSize() const;
  void validate() const;
};

// What TorcsTaskConfig::track_angles accepts.
bool trackAnglesValid(const std::array<double, kScrTrackSensors>& angles_deg);

// The observation of `sensors` after `previous_action` was held (read only when the config
// observes it): config.stateSize() values.
void torcsObservation(const TorcsTaskConfig& config, const ScrSensors& sensors, const Scalar* previous_action,
                      Scalar* state);

// True when every sensor the task reads is finite. Our SCR client refuses such packets already;
// a CarState over ROS may come from any publisher.
bool torcsSensorsFinite(const ScrSensors& sensors);

// Turns the simulator's ticks into the learning task's steps, whoever carries the packets (the
// in-process SCR client or the ROS bridge): holds each action for action_repeat ticks, sums the
// reward and judges every tick. A tick whose sensors are not finite ends the episode there
// (kBadSensors, a truncation from the last finite state), never the run.
class TorcsTask {
 public:
  explicit TorcsTask(const TorcsTaskConfig& config);
  const TorcsTaskConfig& config() const { return config_; }
  // A new episode from its first sensor packet. Throws std::invalid_argument when it is not
  // finite (torcsSensorsFinite): the caller starts another race.
  void begin(const ScrSensors& first, Scalar* state);
  // The command for the step's ticks while `action` is held (gears follow the latest speed); the
  // next state observes the action when the config says so.
  // Throws std::invalid_argument when the action is not finite.
  ScrCommand command(const Scalar* action);
  // Takes the next tick's sensors; true when the step is over (held long enough, or the end).
  bool tick(const ScrSensors& sensors);
  // The race stopped delivering packets (ended, or the simulator died): the step is cut there.
  void cut();
  // The finished step's result, and the state it led to.
  StepResult finishStep(Scalar* next_state);

  const ScrSensors& sensors() const { return sensors_; }
  TorcsEpisodeEnd end() const { return end_; }
  int laps() const { return judge_.laps(); }
  double firstLapTime() const { return judge_.firstLapTime(); }
  double bestLapTime() const { return judge_.bestLapTime(); }

 private:
  TorcsTaskConfig config_;
  TorcsEpisodeJudge judge_;
  ScrSensors sensors_;
  Scalar held_[kTorcsActionSize] = {};
  TorcsEpisodeEnd end_ = TorcsEpisodeEnd::kRunning;
  int ticks_ = 0;
  double reward_ = 0.0;
  StepResult result_;
};

// The command for the learned action (steer, throttle, brake in the actor's [-1, 1]).
// `speed` (m/s) and the car's `gear` choose the gear by `gearbox`, which the command carries for
// the ticks it holds for.
ScrCommand torcsCommand(const Scalar* action, double speed, const PedalMapping& pedals, const Gearbox& gearbox = {},
                        int gear = 0);

// A fixed hand-written driver for checks and timing: steers back to the track axis and along it,
// and holds `target_kmh` with throttle and brake; gears automatic.
ScrCommand followTrackAxis(const ScrSensors& sensors, double target_kmh);

}  // namespace bamddpg
