#include "bamddpg/envs/torcs/torcs_environment.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace bamddpg {

void TorcsEnvironmentConfig::validate() const {
  race.validate();
  task.validate();
  if (!(step_timeout_s > 0.0)) throw std::invalid_argument("torcs environment: step_timeout_s must be > 0");
  if (spare_port != 0 && (spare_port < 1 || spare_port > 65535 || spare_port == race.port)) {
    throw std::invalid_argument("torcs environment: spare_port must be 0 or a UDP port other than the race's");
  }
  if (!track_rotation.empty() && track_rotation.front() != race.track) {
    throw std::invalid_argument("torcs environment: track_rotation must begin with race.track");
  }
  for (const std::string& track : track_rotation) {
    if (track.empty()) throw std::invalid_argument("torcs environment: an empty track in track_rotation");
  }
}

namespace {
ScrClientConfig quickClient(const TorcsTaskConfig& task) {
  ScrClientConfig client;
  client.identify_resend_s = 0.05;  // a new race listens within ~0.1 s: do not wait longer than that
  client.track_angles = task.track_angles;
  return client;
}
}  // namespace

TorcsEnvironment::TorcsEnvironment(const TorcsEnvironmentConfig& config)
    : config_((config.validate(), config)),
      races_(config_.race, config_.spare_port, quickClient(config_.task)),
      task_(config.task) {}

void TorcsEnvironment::reset(uint64_t, Scalar* state) {
  const std::vector<std::string>& rotation = config_.track_rotation;
  if (!rotation.empty()) {  // this episode's track, and the next one's for the spare to load
    races_.setTrack(rotation[episodes_ % rotation.size()]);
    races_.setSpareTrack(rotation[(episodes_ + 1) % rotation.size()]);
  }
  ++episodes_;
  races_.next();
  // A race that fails to start (TORCS crashed while loading, say) is tried again before giving up:
  // one bad start must not end a long training run.
  constexpr int kAttempts = 3;
  std::string failure;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    failure = joinRace();
    if (failure.empty()) break;
    races_.race().stop();
    if (attempt == kAttempts) throw std::runtime_error(failure + " (" + std::to_string(kAttempts) + " attempts)");
    std::fprintf(stderr, "%s; starting the race again\n", failure.c_str());
    races_.restartActive();
  }
  races_.startSpare();
  task_.begin(packet_, state);
}

std::string TorcsEnvironment::joinRace() {
  ScrClient& client = races_.client();
  const std::string port = std::to_string(races_.config().port);
  // Identify in short rounds, so that a race that died while loading is noticed at once.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool identified = false;
  while (!(identified = client.identify(0.5)) && std::chrono::steady_clock::now() < deadline) {
    if (!races_.race().running()) {
      return "torcs environment: the race on port " + port +
             " ended before it identified (our robot ends a race "
             "whose port it cannot bind: does another program hold UDP port " +
             port + "?)";
    }
  }
  if (!identified) return "torcs environment: TORCS did not identify on port " + port + " within 60 s";
  if (client.receive(config_.step_timeout_s, packet_) != ScrClientEvent::kSensors) {
    return "torcs environment: no first sensor packet from TORCS on port " + port;
  }
  // A new race begins on the grid, before the start signal. A race already under way answered in
  // its place: another simulator holds the port (one left over by a killed process?).
  if (packet_.cur_lap_time > 0.0) {
    return "torcs environment: a race already under way answered on port " + port + " (another torcs-bin holds it)";
  }
  return "";
}

// One command per step: our robot module drives the step's other ticks with it itself
// (ScrCommand::hold, the gear per tick as task_.command() would give it), so TORCS runs the
// step's ticks without waiting for this process; every tick's packet is still read and judged.
// An episode that ends before the step's last tick leaves the rest of the step's packets to the
// race's next identification, which drops them.
StepResult TorcsEnvironment::step(const Scalar* action, Scalar* next_state) {
  ScrCommand command = task_.command(action);
  command.hold = task_.config().action_repeat - 1;
  races_.client().send(command);
  for (bool step_over = false; !step_over;) {
    ScrClient& client = races_.client();
    const ScrClientEvent event = client.receive(config_.step_timeout_s, packet_);
    if (event != ScrClientEvent::kSensors) {
      // The race ended (all laps run, the car eliminated) or TORCS stopped answering: the episode
      // is cut there; a dead simulator makes the next reset start a new one.
      if (event == ScrClientEvent::kTimeout) races_.race().stop();
      task_.cut();
      break;
    }
    step_over = task_.tick(packet_);
  }
  return task_.finishStep(next_state);
}

}  // namespace bamddpg
