#include "bamddpg/envs/torcs/torcs_race.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bamddpg/util/settings.h"

extern char** environ;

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
  const bool id_valid =
      !client_id.empty() && client_id.size() <= 64 && std::all_of(client_id.begin(), client_id.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
      });
  if (!id_valid) throw std::invalid_argument("torcs race: client_id must be 1-64 letters, digits, _ or -");
  for (double seconds : {identify_s, sync_limit_s}) {
    if (!(seconds >= 0.01 && seconds <= 86400.0)) {
      throw std::invalid_argument("torcs race: identify_s and sync_limit_s must be 0.01 to 86400 s");
    }
  }
}

TorcsRace::TorcsRace(const TorcsRaceConfig& config) : config_((config.validate(), config)) {}

TorcsRace::~TorcsRace() { endLauncher(); }

namespace {

// posix_spawn's argument and environment arrays, pointing into `strings`.
std::vector<char*> pointersTo(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  for (std::string& s : strings) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return pointers;
}

// A child starts with every signal at its default and none blocked: this process may block or
// ignore some in its threads, and a torcs-bin that ignored SIGTERM would outlast a user's kill.
void resetSignals(posix_spawnattr_t& attributes, short flags) {
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setsigdefault(&attributes, &all);
  posix_spawnattr_setflags(&attributes, static_cast<short>(flags | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF));
}

void reap(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

// Waits up to `seconds` for `pid` to end; true when it did (and was reaped).
bool reapWithin(pid_t pid, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// What the launcher printed up to its "ready" line, without it; `ready` tells whether it came.
std::string readUntilReady(int fd, double seconds, bool& ready) {
  std::string text;
  ready = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  char buffer[4096];
  const std::string marker = "ready\n";
  while (std::chrono::steady_clock::now() < deadline) {
    // "ready" on a line of its own, last: what comes before it is the specification.
    const size_t before = text.size() - std::min(text.size(), marker.size());
    if (text.compare(before, std::string::npos, marker) == 0 && (before == 0 || text[before - 1] == '\n')) {
      text.resize(before);
      ready = true;
      return text;
    }
    pollfd readable{fd, POLLIN, 0};
    if (::poll(&readable, 1, 100) < 0 && errno != EINTR) break;
    if ((readable.revents & (POLLIN | POLLHUP)) == 0) continue;
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the launcher ended
    text.append(buffer, static_cast<size_t>(n));
  }
  return text;
}

std::string withoutTrailingNewlines(std::string text) {
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

}  // namespace

namespace {

std::vector<std::string> launcherArguments(const TorcsRaceConfig& config) {
  std::vector<std::string> args = {"bash",
                                   config.race_script,
                                   "--serve",
                                   "--driver-dir",
                                   config.driver_dir,
                                   "--track",
                                   config.track,
                                   "--laps",
                                   std::to_string(config.laps),
                                   "--port",
                                   std::to_string(config.port)};
  if (config.sync) args.push_back("--sync");
  if (!config.work_dir.empty()) args.insert(args.end(), {"--work", config.work_dir});
  if (!config.borders_file.empty()) args.insert(args.end(), {"--borders", config.borders_file});
  args.insert(args.end(), {"--id", config.client_id, "--identify-s", settingText(config.identify_s), "--sync-limit-s",
                           settingText(config.sync_limit_s)});
  return args;
}

// This process's environment with the launcher's variables and the zygote's socket set anew, and
// no other robot variable: the races obey only their configuration (an inherited
// BAMDDPG_SCR_ZYGOTE_FD would name a descriptor of some other process, a BAMDDPG_SCR_ADDRESS open
// them to the network).
std::vector<std::string> raceEnvironment(const std::vector<std::string>& launcher_variables, int zygote_fd) {
  std::vector<std::string> set = launcher_variables;
  set.push_back(std::string("BAMDDPG_SCR_ZYGOTE_FD=") + std::to_string(zygote_fd));
  std::vector<std::string> environment;
  for (char** variable = environ; *variable != nullptr; ++variable) {
    const std::string entry = *variable;
    const std::string name = entry.substr(0, entry.find('=') + 1);
    bool replaced = name.rfind("BAMDDPG_SCR_", 0) == 0;
    for (const std::string& ours : set) replaced = replaced || ours.compare(0, name.size(), name) == 0;
    if (!replaced) environment.push_back(entry);
  }
  environment.insert(environment.end(), set.begin(), set.end());
  return environment;
}

}  // namespace

void TorcsRace::startLauncher() {
  int guard[2], output[2];
  if (::pipe2(guard, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("torcs race: cannot make the launcher's pipe: ") + std::strerror(errno));
  }
  if (::pipe2(output, O_CLOEXEC) != 0) {
    ::close(guard[0]);
    ::close(guard[1]);
    throw std::runtime_error(std::string("torcs race: cannot make the launcher's pipe: ") + std::strerror(errno));
  }
  std::vector<std::string> args = launcherArguments(config_);
  std::vector<char*> argv = pointersTo(args);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_adddup2(&files, guard[0], 0);
  posix_spawn_file_actions_adddup2(&files, output[1], 1);
  posix_spawn_file_actions_adddup2(&files, output[1], 2);
  // Nothing else of this process (its logs; in the bridge, roscpp's sockets), close-on-exec or not.
  posix_spawn_file_actions_addclosefrom_np(&files, 3);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  // A group of its own: a Ctrl-C at the terminal goes to this program, which ends its races; the
  // launcher must not clean up under races still being driven.
  posix_spawnattr_setpgroup(&attributes, 0);
  resetSignals(attributes, POSIX_SPAWN_SETPGROUP);
  const int failed = ::posix_spawnp(&launcher_, argv[0], &files, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attributes);
  ::close(guard[0]);
  ::close(output[1]);
  if (failed != 0) {
    launcher_ = -1;
    ::close(guard[1]);
    ::close(output[0]);
    throw std::runtime_error(std::string("torcs race: cannot start the race launcher: ") + std::strerror(failed));
  }
  guard_fd_ = guard[1];
  bool ready = false;
  // TORCS's own set-up, the first time on a machine, takes half a second; far longer under load.
  const std::string text = readUntilReady(output[0], 120.0, ready);
  ::close(output[0]);
  try {
    if (!ready) {
      throw std::runtime_error("torcs race: the launcher could not prepare the race on port " +
                               std::to_string(config_.port) + ": " + withoutTrailingNewlines(text));
    }
    spec_ = parseTorcsLaunchSpec(text);
  } catch (...) {
    endLauncher();
    throw;
  }
  environment_ = raceEnvironment(spec_.env, kZygoteFd);
}

bool TorcsRace::launcherRunning() {
  if (launcher_ <= 0) return false;
  int status = 0;
  if (::waitpid(launcher_, &status, WNOHANG) == 0) return true;
  // Gone (killed by hand, or by the OOM killer): its guard has killed the races' group. Said, as the
  // race under way is lost; the caller starts another launcher.
  std::fprintf(stderr, "torcs race: the launcher of port %d ended (%s %d); starting another\n", config_.port,
               WIFSIGNALED(status) ? "signal" : "exit status",
               WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
  launcher_ = -1;
  ::close(guard_fd_);
  guard_fd_ = -1;
  return false;
}

void TorcsRace::endLauncher() {
  endZygote();
  if (launcher_ <= 0) return;
  ::close(guard_fd_);  // the end of its input: it removes the race files and ends
  guard_fd_ = -1;
  if (!reapWithin(launcher_, 10.0)) {
    ::kill(launcher_, SIGKILL);  // its guard still removes the files
    reap(launcher_);
  }
  launcher_ = -1;
}

void TorcsRace::startZygote() {
  int sockets[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sockets) != 0) {
    throw std::runtime_error(std::string("torcs race: cannot make the zygote's socket: ") + std::strerror(errno));
  }
  // torcs-bin's end goes to descriptor 3; from a number of its own, since a dup2 onto itself would
  // keep the close-on-exec flag.
  const int theirs = ::fcntl(sockets[1], F_DUPFD_CLOEXEC, 10);
  ::close(sockets[1]);
  if (theirs < 0) {
    ::close(sockets[0]);
    throw std::runtime_error(std::string("torcs race: cannot make the zygote's socket: ") + std::strerror(errno));
  }
  std::vector<std::string> args = spec_.args, environment = environment_;
  std::vector<char*> argv = pointersTo(args), envp = pointersTo(environment);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, 1, spec_.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&files, 1, 2);
  posix_spawn_file_actions_adddup2(&files, theirs, kZygoteFd);
  posix_spawn_file_actions_addclosefrom_np(&files, kZygoteFd + 1);  // and nothing else of this process
  posix_spawn_file_actions_addchdir_np(&files, spec_.dir.c_str());
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  // The launcher's group, which its guard kills if this process dies: a race is never without a
  // guard. Not this program's group either, so a Ctrl-C reaches only the program.
  posix_spawnattr_setpgroup(&attributes, spec_.group);
  resetSignals(attributes, POSIX_SPAWN_SETPGROUP);
  const int failed = ::posix_spawn(&zygote_, argv[0], &files, &attributes, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attributes);
  ::close(theirs);
  if (failed != 0) {
    zygote_ = -1;
    ::close(sockets[0]);
    throw std::runtime_error("torcs race: cannot start " + spec_.args.front() + " in " + spec_.dir + ": " +
                             std::strerror(failed));
  }
  zygote_socket_ = sockets[0];
}

bool TorcsRace::zygoteRunning() {
  if (zygote_ <= 0) return false;
  int status = 0;
  if (::waitpid(zygote_, &status, WNOHANG) == 0) return true;
  // Killed (by hand, or by the OOM killer) or crashed: said, as the race under way is lost with it;
  // the next start() starts another.
  std::fprintf(stderr,
               "torcs race: the race zygote of port %d (pid %d) ended (%s %d); starting another with the next race\n",
               config_.port, static_cast<int>(zygote_), WIFSIGNALED(status) ? "signal" : "exit status",
               WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status));
  zygote_ = -1;  // its race died with it
  ::close(zygote_socket_);
  zygote_socket_ = -1;
  race_requested_ = false;
  return false;
}

void TorcsRace::endZygote() {
  if (zygote_ <= 0) return;
  ::close(zygote_socket_);  // the end of its socket: it kills its race and exits
  zygote_socket_ = -1;
  if (!reapWithin(zygote_, 10.0)) {
    ::kill(zygote_, SIGKILL);  // its race dies with it
    reap(zygote_);
  }
  zygote_ = -1;
  race_requested_ = false;
}

bool TorcsRace::readZygote(double wait_s) {
  char message[64];
  const int wait_ms = static_cast<int>(wait_s * 1000.0);
  pollfd readable{zygote_socket_, POLLIN, 0};
  if (::poll(&readable, 1, wait_ms) <= 0) return false;
  const ssize_t n = ::recv(zygote_socket_, message, sizeof(message) - 1, MSG_DONTWAIT);
  if (n <= 0) return false;  // its end: zygoteRunning() notices once it has exited
  message[n] = '\0';
  // "s PID" (the requested race runs) changes nothing here; "e PID STATUS": the race is over.
  if (message[0] == 'e') race_requested_ = false;
  return true;
}

void TorcsRace::start() {
  stop();
  if (!launcherRunning()) {
    endZygote();  // the launcher's guard has killed it, or is about to
    startLauncher();
  }
  std::error_code ignored;
  // Only a race that ran its laps writes results: they would pile up over thousands of races.
  if (!spec_.results.empty()) std::filesystem::remove_all(spec_.results, ignored);
  if (!zygoteRunning()) startZygote();
  const char request = 's';
  // A zygote that has just died takes none: the race then ends at once, as a race that died
  // while loading does, and the caller starts another.
  race_requested_ = ::send(zygote_socket_, &request, 1, MSG_NOSIGNAL) == 1;
}

bool TorcsRace::running() {
  if (!race_requested_ || !zygoteRunning()) return false;
  while (readZygote(0.0)) {
  }
  return race_requested_;
}

void TorcsRace::stop() {
  if (!race_requested_ || !zygoteRunning()) return;
  const char request = 'k';
  if (::send(zygote_socket_, &request, 1, MSG_NOSIGNAL) == 1) {
    // A race still starting is first started, then killed: the zygote answers in order.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (race_requested_ && zygoteRunning() && std::chrono::steady_clock::now() < deadline) {
      readZygote(0.1);
    }
  }
  if (race_requested_) endZygote();  // no answer: the race goes with its zygote
}

}  // namespace bamddpg
