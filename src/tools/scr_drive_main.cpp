// bamddpg_scr_drive: drives one SCR car with a fixed hand-written controller and reports the
// simulator's step rate and the laps; a trivial policy for checking TORCS, the robot module and
// the protocol end to end, for timing the loop without any learning, and (--speed 300: full
// throttle, --seconds) for comparing gearboxes by the distance a car covers from the grid.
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
};

struct DriveResult {
  int steps = 0;
  std::string ending = "shutdown";
  ScrSensors last;
  int laps = 0;
};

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
    command.meta = o.restart_after > 0 && r.steps >= o.restart_after;
    client.send(command);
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
                 "  --seconds S       stop S s of race time after the start signal (0: at the step limit)\n";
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
  std::printf("bad_packets: %lu\nforeign_packets: %lu\n", static_cast<unsigned long>(client.counters().bad_packets),
              static_cast<unsigned long>(client.counters().foreign_packets));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_scr_drive", argc, argv, run); }
