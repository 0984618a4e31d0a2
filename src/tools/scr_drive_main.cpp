// bamddpg_scr_drive: drives one SCR car with a fixed hand-written controller and reports the
// simulator's step rate and the laps; a trivial policy for checking TORCS, the robot module and
// the protocol end to end, for timing the loop without any learning, and (--speed 300: full
// throttle, --seconds) for comparing gearboxes by the distance a car covers from the grid; with
// --brake, how far and how steerably the car stops from a speed with a fixed brake pedal.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "bamddpg/envs/torcs/scr_client.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/util/settings.h"
#include "flags.h"

using namespace bamddpg;

namespace {

struct DriveOptions {
  int max_steps = 2000;
  double speed = 80.0;  // km/h the driver holds
  int restart_after = 0;
  Gearbox gearbox;
  double seconds = 0.0;  // of race time; 0: no limit
  // Braking (brake > 0): at full throttle up to brake_from_kmh, then the brake alone, steering
  // brake_steer more to the left than the axis follower would, down to brake_to_kmh.
  double brake = 0.0;
  double brake_from_kmh = 200.0;
  double brake_to_kmh = 60.0;
  double brake_steer = 0.0;
  // > 0: a wheel slipping more than this share of the car's speed eases the brake (down to none
  // at twice it): what an anti-lock filter, as TORCS's robots have, would do.
  double brake_slip_limit = 0.0;
};

// What braking did: the distance and time it took, where the car went, when a front wheel locked.
struct BrakingResult {
  bool started = false;
  bool done = false;
  double start_dist = 0.0, start_time = 0.0, start_track_pos = 0.0;
  // m, from the wheels' and the car's speed as it began (at full throttle the driven wheels spin a
  // little faster than the road, so their slip reads a little high)
  std::array<double, 4> wheel_radius{};
  double front_locked_after = -1.0;  // s; -1: never
  double distance = 0.0, seconds = 0.0, track_pos_change = 0.0;
};

struct DriveResult {
  BrakingResult braking;
  int steps = 0;
  std::string ending = "shutdown";
  ScrSensors last;
  int laps = 0;
};

// Turns `command` into the braking test's once the car is fast enough; true when it is over.
bool brakeTest(const ScrSensors& s, const DriveOptions& o, BrakingResult& b, ScrCommand& command) {
  const double kmh = s.speed_x * kKmhPerMs;
  if (!b.started) {
    if (kmh < o.brake_from_kmh) {
      command.accel = 1.0;
      command.brake = 0.0;
      return false;
    }
    b.started = true;
    b.start_dist = s.dist_raced;
    b.start_time = s.cur_lap_time;
    b.start_track_pos = s.track_pos;
    for (size_t k = 0; k < 4; ++k) b.wheel_radius[k] = s.speed_x / std::max(s.wheel_spin_vel[k], 1e-6);
  }
  double worst_grip = 1.0;  // the slowest wheel's surface speed over the car's
  for (size_t k = 0; k < 4; ++k) {
    worst_grip = std::min(worst_grip, s.wheel_spin_vel[k] * b.wheel_radius[k] / std::max(s.speed_x, 1e-6));
  }
  const bool front_locked = std::min(s.wheel_spin_vel[0], s.wheel_spin_vel[1]) * b.wheel_radius[0] < 0.05 * s.speed_x;
  if (front_locked && b.front_locked_after < 0.0) b.front_locked_after = s.cur_lap_time - b.start_time;
  command.accel = 0.0;
  command.brake = o.brake;
  const double slip = 1.0 - worst_grip;
  if (o.brake_slip_limit > 0.0 && slip > o.brake_slip_limit) {
    command.brake *= std::max(0.0, 1.0 - (slip - o.brake_slip_limit) / o.brake_slip_limit);
  }
  command.steer = std::clamp(command.steer + o.brake_steer, -1.0, 1.0);
  b.distance = s.dist_raced - b.start_dist;
  b.seconds = s.cur_lap_time - b.start_time;
  b.track_pos_change = s.track_pos - b.start_track_pos;
  b.done = kmh <= o.brake_to_kmh;
  return b.done;
}

DriveResult drive(ScrClient& client, const DriveOptions& o) {
  TorcsEpisodeConfig episode;
  episode.max_steps = o.max_steps;
  TorcsEpisodeJudge judge(episode);
  DriveResult r;
  ScrSensors& sensors = r.last;
  for (;;) {
    const ScrClientEvent event = client.receive(10.0, sensors);
    if (event == ScrClientEvent::kShutdown) break;
    if (event != ScrClientEvent::kSensors) {
      r.ending = event == ScrClientEvent::kRestart ? "restart" : "server silent for 10 s";
      break;
    }
    ++r.steps;
    ScrCommand command = followTrackAxis(sensors, o.speed);
    command.gear = o.gearbox.gear(sensors.speed_x, sensors.gear);
    // On the grid the throttle would only spin the wheels at the start signal.
    if (sensors.cur_lap_time <= 0.0) command.accel = 0.0;
    const bool braked = o.brake > 0.0 && sensors.cur_lap_time > 0.0 && brakeTest(sensors, o, r.braking, command);
    command.meta = (o.restart_after > 0 && r.steps >= o.restart_after) || braked;
    client.send(command);
    if (braked) {
      r.ending = "braked";
      break;
    }
    const TorcsEpisodeEnd end = judge.judge(sensors);
    if (end != TorcsEpisodeEnd::kRunning && end != TorcsEpisodeEnd::kStepLimit) {
      r.ending = torcsEpisodeEndName(end);
      break;
    }
    if (o.seconds > 0.0 && sensors.cur_lap_time >= o.seconds) {
      r.ending = "time";
      break;
    }
    if (r.steps >= o.max_steps) {
      r.ending = "step limit";
      break;
    }
  }
  r.laps = judge.laps();
  return r;
}

int run(int argc, char** argv) {
  tools::Flags flags(argc, argv, {"help"});
  if (flags.flag("help")) {
    std::cout << "usage: bamddpg_scr_drive [--port 3001] [--steps 2000] [--speed 80] [--restart-after 0]\n"
                 "         [--upshifts 50,80,110,140,170] [--downshift-margin 0] [--seconds 0]\n"
                 "  --upshifts, --downshift-margin  the automatic gearbox (km/h; gear_upshift_kmh,\n"
                 "                    gear_downshift_margin_kmh)\n"
                 "  --seconds S       stop S s of race time after the start signal (0: at the step limit)\n"
                 "  [--brake B] [--brake-from 200] [--brake-to 60] [--brake-steer 0] [--brake-slip-limit 0]\n"
                 "  --brake B         full throttle to --brake-from km/h, then brake pedal B alone (and\n"
                 "                    --brake-steer more left steering) to --brake-to km/h, and report it\n"
                 "  --brake-slip-limit L  ease the brake when a wheel slips more than L of the car's speed\n";
    return 0;
  }
  ScrClientConfig config;
  config.server_port = flags.number("port", 3001);
  DriveOptions o;
  o.max_steps = flags.number("steps", o.max_steps);
  o.speed = flags.number("speed", o.speed);
  o.restart_after = flags.number("restart-after", 0);
  // The gearbox through the settings' own readers: the same lists and checks as the policy's.
  auto gear_flags = std::make_shared<TextSettings>();
  gear_flags->set("gear_upshift_kmh", flags.text("upshifts", "[50, 80, 110, 140, 170]"), "--upshifts");
  gear_flags->set("gear_downshift_margin_kmh", flags.text("downshift-margin", "0"), "--downshift-margin");
  o.gearbox = readGearbox(SettingsReader(gear_flags));
  o.seconds = flags.number("seconds", 0.0);
  o.brake = flags.number("brake", 0.0);
  o.brake_from_kmh = flags.number("brake-from", o.brake_from_kmh);
  o.brake_to_kmh = flags.number("brake-to", o.brake_to_kmh);
  o.brake_steer = flags.number("brake-steer", 0.0);
  o.brake_slip_limit = flags.number("brake-slip-limit", 0.0);
  if (!(o.brake >= 0.0 && o.brake <= 1.0) || !(o.brake_to_kmh < o.brake_from_kmh) || !(o.brake_slip_limit >= 0.0)) {
    throw std::invalid_argument("--brake must be in [0, 1], --brake-to below --brake-from, --brake-slip-limit >= 0");
  }
  flags.rejectUnknown();
  ScrClient client(config);
  if (!client.identify(30.0))
    throw std::runtime_error("no SCR server answered on port " + std::to_string(config.server_port));
  const auto start = std::chrono::steady_clock::now();
  const DriveResult r = drive(client, o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "steps: %d\nsteps_per_s: %.0f\nlaps: %d\nrace_time_s: %.2f\ndist_raced_m: %.1f\nlast_speed_kmh: %.1f\n"
      "ending: %s\n",
      r.steps, r.steps / std::max(wall, 1e-9), r.laps, r.last.cur_lap_time, r.last.dist_raced,
      r.last.speed_x * kKmhPerMs, r.ending.c_str());
  if (r.braking.done) {
    std::printf("braking_m: %.1f\nbraking_s: %.2f\ntrack_pos_change: %.3f\nfront_locked_after_s: %.2f\n",
                r.braking.distance, r.braking.seconds, r.braking.track_pos_change, r.braking.front_locked_after);
  }
  std::printf("bad_packets: %lu\nforeign_packets: %lu\n", static_cast<unsigned long>(client.counters().bad_packets),
              static_cast<unsigned long>(client.counters().foreign_packets));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_scr_drive", argc, argv, run); }
