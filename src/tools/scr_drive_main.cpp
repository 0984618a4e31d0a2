// bamddpg_scr_drive: drives one SCR car with a fixed hand-written controller and reports the
// simulator's step rate and the laps; a trivial policy for checking TORCS, the robot module and
// the protocol end to end, and for timing the loop without any learning.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "bamddpg/envs/torcs/scr_client.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "flags.h"

using namespace bamddpg;

namespace {

int run(int argc, char** argv) {
  tools::Flags flags(argc, argv, {"help"});
  if (flags.flag("help")) {
    std::cout << "usage: bamddpg_scr_drive [--port 3001] [--steps 2000] [--speed 80] [--restart-after 0]\n";
    return 0;
  }
  ScrClientConfig config;
  config.server_port = flags.number("port", 3001);
  const int max_steps = flags.number("steps", 2000);
  const double speed = flags.number("speed", 80.0);
  const int restart_after = flags.number("restart-after", 0);
  flags.rejectUnknown();
  ScrClient client(config);
  if (!client.identify(30.0))
    throw std::runtime_error("no SCR server answered on port " + std::to_string(config.server_port));

  TorcsEpisodeConfig episode;
  episode.max_steps = max_steps;
  TorcsEpisodeJudge judge(episode);
  ScrSensors sensors;
  int steps = 0;
  const auto start = std::chrono::steady_clock::now();
  std::string ending = "shutdown";
  for (;;) {
    const ScrClientEvent event = client.receive(10.0, sensors);
    if (event == ScrClientEvent::kShutdown) break;
    if (event == ScrClientEvent::kRestart) {
      ending = "restart";
      break;
    }
    if (event == ScrClientEvent::kTimeout) {
      ending = "server silent for 10 s";
      break;
    }
    ++steps;
    ScrCommand command = followTrackAxis(sensors, speed);
    command.meta = restart_after > 0 && steps >= restart_after;
    client.send(command);
    const TorcsEpisodeEnd end = judge.judge(sensors);
    if (end != TorcsEpisodeEnd::kRunning && end != TorcsEpisodeEnd::kStepLimit) {
      ending = torcsEpisodeEndName(end);
      break;
    }
    if (steps >= max_steps) {
      ending = "step limit";
      break;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("steps: %d\nsteps_per_s: %.0f\nlaps: %d\ndist_raced_m: %.1f\nlast_speed_kmh: %.1f\nending: %s\n", steps,
              steps / std::max(wall, 1e-9), judge.laps(), sensors.dist_raced, sensors.speed_x * kKmhPerMs,
              ending.c_str());
  std::printf("bad_packets: %lu\nforeign_packets: %lu\n", static_cast<unsigned long>(client.counters().bad_packets),
              static_cast<unsigned long>(client.counters().foreign_packets));
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_scr_drive", argc, argv, run); }
