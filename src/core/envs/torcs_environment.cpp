#include "bamddpg/envs/torcs_environment.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace bamddpg {

void TorcsEnvironmentConfig::validate() const {
  if (race_script.empty() || !std::ifstream(race_script)) {
    throw std::invalid_argument("torcs environment: race_script '" + race_script + "' does not exist");
  }
  if (driver_dir.empty() || !std::ifstream(driver_dir + "/bamddpg_scr.so")) {
    throw std::invalid_argument("torcs environment: no bamddpg_scr.so in driver_dir '" + driver_dir + "'");
  }
  if (laps < 1) throw std::invalid_argument("torcs environment: laps must be >= 1");
  if (port < 1 || port > 65535) throw std::invalid_argument("torcs environment: port is not a UDP port");
  if (!(step_timeout_s > 0.0)) throw std::invalid_argument("torcs environment: step_timeout_s must be > 0");
  reward.validate();
  episode.validate();
}

TorcsEnvironment::TorcsEnvironment(const TorcsEnvironmentConfig& config)
    : config_((config.validate(), config)), judge_(config.episode) {
  ScrClientConfig client;
  client.server_port = config_.port;
  client.identify_resend_s = 0.2;
  client_ = std::make_unique<ScrClient>(client);
}

TorcsEnvironment::~TorcsEnvironment() { endRace(); }

void TorcsEnvironment::endRace() {
  if (race_ <= 0) return;
  // SIGTERM lets the launcher kill its torcs-bin (SIGINT may be ignored in a background job);
  // SIGKILL if it does not end in time.
  ::kill(race_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  int status = 0;
  while (::waitpid(race_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(race_, SIGKILL);
      ::waitpid(race_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  race_ = -1;
}

void TorcsEnvironment::reset(uint64_t, Scalar* state) {
  endRace();
  std::vector<std::string> args = {"bash", config_.race_script, "--driver-dir", config_.driver_dir, "--track",
                                   config_.track, "--laps", std::to_string(config_.laps), "--port",
                                   std::to_string(config_.port)};
  if (config_.sync) args.push_back("--sync");
  if (!config_.work_dir.empty()) {
    args.push_back("--work");
    args.push_back(config_.work_dir);
  }
  race_ = ::fork();
  if (race_ < 0) throw std::runtime_error("torcs environment: cannot start the race launcher");
  if (race_ == 0) {
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  if (!client_->identify(60.0)) {
    endRace();
    throw std::runtime_error("torcs environment: TORCS did not identify on port " + std::to_string(config_.port));
  }
  if (client_->receive(config_.step_timeout_s, sensors_) != ScrClientEvent::kSensors) {
    endRace();
    throw std::runtime_error("torcs environment: no first sensor packet from TORCS");
  }
  judge_.reset();
  end_ = TorcsEpisodeEnd::kRunning;
  torcsObservation(sensors_, state);
}

StepResult TorcsEnvironment::step(const Scalar* action, Scalar* next_state) {
  for (int i = 0; i < kTorcsActionSize; ++i) {
    if (!std::isfinite(action[i])) throw std::invalid_argument("torcs environment: action is not finite");
  }
  client_->send(torcsCommand(action, sensors_.speed_x));
  StepResult result;
  const ScrClientEvent event = client_->receive(config_.step_timeout_s, sensors_);
  if (event != ScrClientEvent::kSensors) {
    // The race ended (all laps run, the car eliminated) or TORCS stopped answering: the episode is
    // cut there; a dead simulator makes the next reset start a new one.
    if (event == ScrClientEvent::kTimeout) endRace();
    result.truncated = true;
    torcsObservation(sensors_, next_state);
    return result;
  }
  result.reward = static_cast<Scalar>(torcsReward(sensors_, config_.reward));
  end_ = judge_.judge(sensors_);
  result.terminal = end_ == TorcsEpisodeEnd::kOffTrack || end_ == TorcsEpisodeEnd::kBackwards;
  result.success = end_ == TorcsEpisodeEnd::kLapComplete;
  result.truncated = end_ == TorcsEpisodeEnd::kNoProgress || end_ == TorcsEpisodeEnd::kStepLimit || result.success;
  torcsObservation(sensors_, next_state);
  return result;
}

}  // namespace bamddpg
