#include "bamddpg/envs/torcs_race.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace bamddpg {

bool torcsTrackInstalled(const std::string& track, const std::string& track_dir) {
  const size_t slash = track.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == track.size()) return false;
  if (track.find('/', slash + 1) != std::string::npos || track.find("..") != std::string::npos) return false;
  struct stat st;
  return ::stat((track_dir + "/" + track).c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

void TorcsRaceConfig::validate() const {
  if (race_script.empty() || !std::ifstream(race_script)) {
    throw std::invalid_argument("torcs race: race_script '" + race_script + "' does not exist");
  }
  if (driver_dir.empty() || !std::ifstream(driver_dir + "/bamddpg_scr.so")) {
    throw std::invalid_argument("torcs race: no bamddpg_scr.so in driver_dir '" + driver_dir + "'");
  }
  if (track.empty()) throw std::invalid_argument("torcs race: track is empty");
  if (laps < 1) throw std::invalid_argument("torcs race: laps must be >= 1");
  if (port < 1 || port > 65535) throw std::invalid_argument("torcs race: port is not a UDP port");
}

TorcsRace::TorcsRace(const TorcsRaceConfig& config) : config_((config.validate(), config)) {}

TorcsRace::~TorcsRace() { stop(); }

void TorcsRace::start() {
  stop();
  std::vector<std::string> args = {"bash", config_.race_script, "--driver-dir", config_.driver_dir, "--track",
                                   config_.track, "--laps", std::to_string(config_.laps), "--port",
                                   std::to_string(config_.port)};
  if (config_.sync) args.push_back("--sync");
  if (!config_.work_dir.empty()) {
    args.push_back("--work");
    args.push_back(config_.work_dir);
  }
  if (!config_.borders_file.empty()) {
    args.push_back("--borders");
    args.push_back(config_.borders_file);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  launcher_ = ::fork();
  if (launcher_ < 0) throw std::runtime_error("torcs race: cannot start the race launcher");
  if (launcher_ == 0) {
    // A parent killed without a chance to stop() (SIGKILL, a crash) still takes its race along:
    // the launcher gets SIGTERM and ends torcs-bin; a stale race would hold the port.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(1);  // the parent died before prctl
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
}

bool TorcsRace::running() {
  if (launcher_ <= 0) return false;
  int status = 0;
  if (::waitpid(launcher_, &status, WNOHANG) == 0) return true;
  launcher_ = -1;
  return false;
}

void TorcsRace::stop() {
  if (launcher_ <= 0) return;
  ::kill(launcher_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  int status = 0;
  while (::waitpid(launcher_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(launcher_, SIGKILL);
      ::waitpid(launcher_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  launcher_ = -1;
}

}  // namespace bamddpg
