// SIGKILLs at random moments, as the OOM killer would send them: first to the race launcher run on
// its own (a race by hand), then to a program whose TorcsRace starts race after race (a trainer),
// then to each one's whole process group, and last, with that program alive, to its launcher alone
// and to its race zygote alone, which it must report and get over.
// No trap runs, yet neither a torcs-bin, nor a `timeout`, nor a launcher or its guard, nor a
// temporary directory, nor a half-made TORCS set-up may be left. Every process of a launch carries
// the variable BAMDDPG_LAUNCH_UNDER_TEST=K, whoever started it, which is how the test finds what
// is left of launch K.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "../common/processes.h"
#include "bamddpg/envs/torcs/torcs_race.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kKills = 200;
constexpr int kOwnerKills = 100;
constexpr int kGroupKills = 50;
constexpr int kPartKills = 50;
constexpr int kPort = 3118;
// Cleaning up after a kill must take less than this (the guard needs milliseconds).
constexpr double kCleanLimitS = 5.0;

// In a forked child: what every process of launch K inherits, and a process group of its own
// (as a shell's job), which a kill of the group ends whole.
void becomeLaunch(int launch, const fs::path& tmp, const fs::path& cache) {
  ::setpgid(0, 0);
  ::setenv("BAMDDPG_LAUNCH_UNDER_TEST", std::to_string(launch).c_str(), 1);
  ::setenv("TMPDIR", tmp.c_str(), 1);
  ::setenv("XDG_CACHE_HOME", cache.c_str(), 1);
  std::freopen("/dev/null", "w", stdout);
  std::freopen("/dev/null", "w", stderr);
}

pid_t startLauncher(int launch, const fs::path& tmp, const fs::path& cache) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    becomeLaunch(launch, tmp, cache);
    ::execlp("bash", "bash", BAMDDPG_TORCS_RACE, "--driver-dir", BAMDDPG_TORCS_DRIVER_DIR, "--port",
             std::to_string(kPort).c_str(), "--sync", "--time-limit", "120", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// A program that starts a race on its TorcsRace every 0-400 ms, until it is killed. (The test
// process has one thread, so the child may do anything after fork.) What its TorcsRace says goes
// to `log`, when given.
pid_t startRaceOwner(int launch, const fs::path& tmp, const fs::path& cache, const fs::path& log = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    becomeLaunch(launch, tmp, cache);
    if (!log.empty() && std::freopen(log.c_str(), "a", stderr) != nullptr) {
      std::setvbuf(stderr, nullptr, _IONBF, 0);  // a file makes it fully buffered: lines lost at the kill
    }
    bamddpg::TorcsRaceConfig config;
    config.race_script = BAMDDPG_TORCS_RACE;
    config.driver_dir = BAMDDPG_TORCS_DRIVER_DIR;
    config.port = kPort;
    std::mt19937 rng(static_cast<unsigned>(launch));
    std::uniform_int_distribution<int> race_ms(0, 400);
    try {
      bamddpg::TorcsRace race(config);
      while (true) {
        try {
          race.start();
        } catch (const std::runtime_error& e) {
          // A launcher killed while it prepared the race: said, and another one started, as a
          // trainer's environment does with a race that did not start.
          std::fprintf(stderr, "race owner: %s\n", e.what());
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(race_ms(rng)));
      }
    } catch (...) {
    }
    ::_exit(1);
  }
  return pid;
}

std::set<pid_t> pidsOf(int launch, const std::string& name = "") {
  std::set<pid_t> pids;
  for (const auto& p :
       bamddpg_test::processesWithVariable("BAMDDPG_LAUNCH_UNDER_TEST=" + std::to_string(launch), name)) {
    pids.insert(p.pid);
  }
  return pids;
}

// The live children of `parent` whose command name is `name`.
std::vector<pid_t> childrenNamed(pid_t parent, const std::string& name) {
  const std::string base = "/proc/" + std::to_string(parent) + "/task/" + std::to_string(parent) + "/children";
  std::istringstream children(bamddpg_test::readProcFile(base));
  std::vector<pid_t> found;
  for (pid_t pid; children >> pid;) {
    std::string comm = bamddpg_test::readProcFile("/proc/" + std::to_string(pid) + "/comm");
    if (!comm.empty() && comm.back() == '\n') comm.pop_back();
    if (comm == name && bamddpg_test::isLive("/proc/" + std::to_string(pid))) found.push_back(pid);
  }
  return found;
}

pid_t ownerOfNoLog(int launch, const fs::path& tmp, const fs::path& cache) {
  return startRaceOwner(launch, tmp, cache);
}

bool torcsBinRuns(int launch) { return !pidsOf(launch, "torcs-bin").empty(); }

// Whether a UDP socket can bind the races' port. A killed torcs-bin whose memory is being torn
// down no longer shows its environment but still holds its port for a moment.
bool portFree() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(kPort);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
  ::close(fd);
  return bound;
}

// What the launch left: its live processes by name, its port held, and the entries of its
// temporary directory and of the cache beside TORCS's completed set-up.
std::string leftovers(int launch, const fs::path& tmp, const fs::path& cache) {
  std::string text = portFree() ? "" : "port " + std::to_string(kPort) + " held ";
  for (const auto& p : bamddpg_test::processesWithVariable("BAMDDPG_LAUNCH_UNDER_TEST=" + std::to_string(launch))) {
    text += p.name + "(" + std::to_string(p.pid) + ") ";
  }
  for (const auto& entry : fs::directory_iterator(tmp)) text += entry.path().string() + " ";
  if (fs::exists(cache / "bamddpg")) {
    for (const auto& entry : fs::directory_iterator(cache / "bamddpg")) {
      // torcs-local-STAMP is the set-up every race copies; torcs-local-STAMP.XXXXXX a half-made one.
      if (entry.path().filename().string().find('.') != std::string::npos) text += entry.path().string() + " ";
    }
  }
  return text;
}

void killWhatIsLeft(int launch) {
  for (const auto& p : bamddpg_test::processesWithVariable("BAMDDPG_LAUNCH_UNDER_TEST=" + std::to_string(launch))) {
    ::kill(p.pid, SIGKILL);
  }
}

// Waits for what launch K left to go; false (a test failure, and what was left cleared away) when
// something is still there after kCleanLimitS.
bool cleanedUp(int launch, const fs::path& tmp, const fs::path& cache, double& slowest_clean_s) {
  const auto killed = Clock::now();
  while (true) {
    const std::string what = leftovers(launch, tmp, cache);
    const double waited = std::chrono::duration<double>(Clock::now() - killed).count();
    if (what.empty()) {
      slowest_clean_s = std::max(slowest_clean_s, waited);
      return true;
    }
    if (waited > kCleanLimitS) {
      ADD_FAILURE() << "launch " << launch << ": left after " << kCleanLimitS << " s: " << what;
      killWhatIsLeft(launch);
      fs::remove_all(tmp);
      fs::create_directories(tmp);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// Starts `kills` launches (numbered from `first_launch`) with `start` and SIGKILLs each after a
// seeded random time: the even ones within `setup_max_ms`, the odd ones 0.1-1.5 s in; with
// `whole_group`, every process of its process group at once (the launch's guard among them unless
// it keeps out of it). Nothing may be left of any of them, and the schedule must reach both stages
// (with and without a torcs-bin running), or the test would show half of what it says.
void killAtRandomMoments(const std::string& what, int first_launch, int kills, unsigned seed, int setup_max_ms,
                         const std::function<pid_t(int, const fs::path&, const fs::path&)>& start,
                         bool whole_group = false) {
  const fs::path tmp = "/tmp/bamddpg_" + what + "_kills_tmp";
  const fs::path cache = "/tmp/bamddpg_" + what + "_kills_cache";  // empty: the first launches set TORCS up
  fs::remove_all(tmp);
  fs::remove_all(cache);
  fs::create_directories(tmp);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> setup_ms(0, setup_max_ms), later_ms(100, 1500);
  int with_torcs = 0;
  int left = 0;
  double slowest_clean_s = 0.0;
  for (int launch = first_launch; launch < first_launch + kills; ++launch) {
    const pid_t victim = start(launch, tmp, cache);
    ASSERT_GT(victim, 0);
    ::setpgid(victim, victim);  // as the child does: the group exists before the kill, whoever runs first
    std::this_thread::sleep_for(std::chrono::milliseconds(launch % 2 == 0 ? setup_ms(rng) : later_ms(rng)));
    if (torcsBinRuns(launch)) ++with_torcs;
    ::kill(whole_group ? -victim : victim, SIGKILL);
    int status = 0;
    ::waitpid(victim, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status)) << "launch " << launch << ": it ended before its kill";
    if (!cleanedUp(launch, tmp, cache, slowest_clean_s)) ++left;
  }
  std::printf(
      "%s kills: %d SIGKILLs at 0-1.5 s, %d of them with torcs-bin running; launches that left anything: "
      "%d; the slowest clean-up took %.3f s\n",
      what.c_str(), kills, with_torcs, left, slowest_clean_s);
  EXPECT_EQ(left, 0);
  EXPECT_GE(with_torcs, kills / 5);
  EXPECT_GE(kills - with_torcs, kills / 5);
  EXPECT_TRUE(fs::exists(cache / "bamddpg")) << "no launch got as far as TORCS's set-up";
  fs::remove_all(tmp);
  fs::remove_all(cache);
}

// Waits up to `limit_s` for `done`.
bool within(double limit_s, const std::function<bool()>& done) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(limit_s);
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

std::set<std::string> entriesOf(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().string());
  return names;
}

// One SIGKILL of the owner's part (its child named `part`) at a random moment: what went with the
// part must be gone within kCleanLimitS (the processes in `doomed`; for the launcher, the race files
// it had made too), and the owner must start a race again. Returns what went wrong, or "".
std::string killPart(pid_t owner, int launch, const std::string& part, const fs::path& tmp) {
  std::vector<pid_t> victims;
  if (!within(20.0, [&] { return !(victims = childrenNamed(owner, part)).empty(); })) return "no " + part + " to kill";
  const bool launcher = part == "bash";
  // The launcher's guard ends the races' whole group (the zygote's too); a zygote takes its races.
  std::set<pid_t> doomed = pidsOf(launch, launcher ? "" : "torcs-bin");
  doomed.erase(owner);
  doomed.insert(victims.front());
  const std::set<std::string> files = launcher ? entriesOf(tmp) : std::set<std::string>{};
  ::kill(victims.front(), SIGKILL);
  const bool cleaned = within(kCleanLimitS, [&] {
    const std::set<pid_t> now = pidsOf(launch);
    for (pid_t pid : doomed) {
      if (now.count(pid)) return false;
    }
    for (const std::string& file : files) {
      if (fs::exists(file)) return false;
    }
    return true;
  });
  if (!cleaned) return "what went with the " + part + " is still there after " + std::to_string(kCleanLimitS) + " s";
  // A new zygote of the owner's with a race of its own: a race the old zygote forked after `doomed`
  // was taken lives a moment before its parent's death takes it, and is no sign that the owner
  // noticed the loss (nor is the old zygote, a zombie until the owner reaps it).
  const bool went_on = within(20.0, [&] {
    for (pid_t zygote : childrenNamed(owner, "torcs-bin")) {
      if (!doomed.count(zygote) && !childrenNamed(zygote, "torcs-bin").empty()) return true;
    }
    return false;
  });
  return went_on ? "" : "the owner started no race after it";
}

// A race owner (a trainer, say) lives through `kills` SIGKILLs of one of its parts, each 0.1-1.5 s
// after the last: `part` "bash" is its --serve launcher, "torcs-bin" its race zygote. Each loss is
// cleaned up, said in the owner's log, and followed by a new race; once its whole group is killed
// at the end, nothing of it is left.
void killPartOfALiveOwner(const std::string& what, const std::string& part, int launch, int kills, unsigned seed) {
  const fs::path tmp = "/tmp/bamddpg_" + what + "_kills_tmp", cache = "/tmp/bamddpg_" + what + "_kills_cache";
  const fs::path log = "/tmp/bamddpg_" + what + "_kills_owner.log";
  for (const fs::path& p : {tmp, cache, log}) fs::remove_all(p);
  fs::create_directories(tmp);
  const pid_t owner = startRaceOwner(launch, tmp, cache, log);
  ASSERT_GT(owner, 0);
  ::setpgid(owner, owner);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pause_ms(100, 1500);
  int failed = 0;
  for (int k = 0; k < kills; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(rng)));
    const std::string wrong = killPart(owner, launch, part, tmp);
    if (!wrong.empty()) ADD_FAILURE() << what << " kill " << k << ": " << wrong;
    failed += !wrong.empty();
  }
  ::kill(-owner, SIGKILL);
  ::waitpid(owner, nullptr, 0);
  double slowest_clean_s = 0.0;
  EXPECT_TRUE(cleanedUp(launch, tmp, cache, slowest_clean_s));
  std::ifstream said(log);
  int reports = 0;
  for (std::string line; std::getline(said, line);) reports += line.find("ended") != std::string::npos;
  std::printf(
      "%s kills: %d SIGKILLs of the %s with its owner alive; kills not cleaned up or not followed by a race: %d; "
      "losses the owner reported: %d\n",
      what.c_str(), kills, part == "bash" ? "launcher" : "zygote", failed, reports);
  EXPECT_EQ(failed, 0);
  EXPECT_GE(reports, kills) << "see " << log;
  fs::remove_all(tmp);
  fs::remove_all(cache);
}

}  // namespace

// Half the kills in the launcher's set-up (torcs-bin starts after about 25 ms on an idle machine
// of 2026, after 0.1 s on a loaded one: 0-60 ms found it running in 62 of 100 kills once), half
// from then through torcs-bin's loading and its wait for a client.
TEST(TorcsLauncher, NothingOutlivesALauncherKilledAtRandomMoments) {
  killAtRandomMoments("launcher", 0, kKills, 20261217, 15, startLauncher);
}

// The trainer's way: one launcher per TorcsRace prepares the files and guards them, and a
// torcs-bin started directly forks each race as a race zygote. Kills land in the launcher's
// preparation (the first launches also run TORCS's own set-up; later ones take about 20 ms), in
// the zygote's loading, and between one race and the next.
TEST(TorcsLauncher, NothingOutlivesARaceOwnerKilledAtRandomMoments) {
  killAtRandomMoments("race_owner", kKills, kOwnerKills, 20261218, 25, ownerOfNoLog);
}

// A shell's job kill, `timeout -s KILL` of a group: the launcher's whole process group at once.
TEST(TorcsLauncher, NothingOutlivesALauncherWhoseProcessGroupIsKilled) {
  killAtRandomMoments("launcher_group", kKills + kOwnerKills, kGroupKills, 20261220, 15, startLauncher, true);
}

TEST(TorcsLauncher, NothingOutlivesARaceOwnerWhoseProcessGroupIsKilled) {
  killAtRandomMoments("race_owner_group", kKills + kOwnerKills + kGroupKills, kGroupKills, 20261221, 25, ownerOfNoLog,
                      true);
}

// The trainer lives on: its launcher killed alone (the OOM killer's pick, say), then its zygote.
TEST(TorcsLauncher, ARaceOwnerGoesOnWhenItsLauncherIsKilled) {
  killPartOfALiveOwner("serve_launcher", "bash", kKills + kOwnerKills + 2 * kGroupKills, kPartKills, 20261222);
}

TEST(TorcsLauncher, ARaceOwnerGoesOnWhenItsZygoteIsKilled) {
  killPartOfALiveOwner("zygote", "torcs-bin", kKills + kOwnerKills + 2 * kGroupKills + 1, kPartKills, 20261223);
}
