// TorcsRaceRotation with a stand-in launcher: a script that serves a "race" which logs its port and
// track, then waits like a race would. No TORCS needed: what is tested is which slot starts which
// race, and when.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bamddpg/envs/torcs/torcs_environment.h"
#include "bamddpg/envs/torcs/torcs_race_rotation.h"

using namespace bamddpg;

namespace {

class RotationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("bamddpg_rotation_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "bamddpg_scr.so").put('\n');
    writeLauncher(loggingZygote());
    race_.race_script = (dir_ / "race.sh").string();
    race_.driver_dir = dir_.string();
    race_.port = 5301;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A launcher whose zygote runs `zygote`, a bash command line that gets "port track" as $0 and
  // the zygote's socket as descriptor 3. The races' process group is led by a `sleep`, which the
  // launcher ends when this test's TorcsRace ends it.
  void writeLauncher(const std::string& zygote) {
    std::ofstream script(dir_ / "race.sh");
    // Arguments: --serve --driver-dir D --track T --laps L --port P [--sync]
    script << "echo $$ > " << (dir_ / "launcher.pid").string() << "\n"
           << "set -m\nsleep 30 < /dev/null > /dev/null 2>&1 &\nholder=$!\nset +m\necho $holder > "
           << (dir_ / "holder.pid").string() << "\ntrap 'kill $holder' EXIT\n"
           << "zygote='" << zygote << "'\n"
           << "printf '%s\\n' 'dir " << dir_.string() << "' 'log " << (dir_ / "race.log").string()
           << "' \"group $holder\" 'arg /bin/bash' 'arg -c' \"arg $zygote\" \"arg $9 $5\" ready\n"
           << "while read -r line; do :; done\n";
  }
  // A zygote whose races log "port track" and wait like a race would.
  std::string loggingZygote() const {
    const std::string starts = (dir_ / "starts").string();
    return "while read -r -n 1 request <&3; do if [ \"$request\" = s ]; then (echo \"$0\" >> " + starts +
           "; exec sleep 30) & race=$!; echo \"s $race\" >&3; else kill -9 $race; wait $race; echo \"e $race 9\" >&3; "
           "fi; done; kill -9 $race";
  }

  // The races started so far, "port track" each, once `count` have been logged (or after 5 s).
  std::vector<std::string> starts(size_t count) const {
    std::vector<std::string> lines;
    for (int tries = 0; tries < 500; ++tries) {
      lines.clear();
      std::ifstream log(dir_ / "starts");
      for (std::string line; std::getline(log, line);) lines.push_back(line);
      if (lines.size() >= count) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return lines;
  }

  std::filesystem::path dir_;
  TorcsRaceConfig race_;
};

}  // namespace

TEST_F(RotationTest, TheSpareLoadsTheNextRaceAndTheSlotsTakeTurns) {
  TorcsRaceRotation races(race_, 5302, ScrClientConfig{});
  ASSERT_TRUE(races.hasSpare());
  races.next();  // nothing loaded yet: the first race starts on the first slot
  EXPECT_EQ(races.config().port, 5301);
  ASSERT_EQ(starts(1).size(), 1u);
  races.startSpare();
  EXPECT_EQ(starts(2), (std::vector<std::string>{"5301 road/aalborg", "5302 road/aalborg"}));
  races.next();  // the spare becomes the race: no start
  EXPECT_EQ(races.config().port, 5302);
  EXPECT_TRUE(races.race().running());
  races.startSpare();  // the race left behind ends, the one after loads on its port
  EXPECT_EQ(starts(3).back(), "5301 road/aalborg");
  races.next();
  EXPECT_EQ(races.config().port, 5301);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(starts(0).size(), 3u) << "switching to a loaded spare starts nothing";

  // Another track: the spare loaded for the old one is dropped, the next race starts now.
  races.setTrack("road/g-track-1");
  races.next();
  EXPECT_EQ(starts(4).back(), "5301 road/g-track-1");
  races.restartActive();
  EXPECT_EQ(starts(5).back(), "5301 road/g-track-1");
  races.stopAll();
  EXPECT_FALSE(races.race().running());
}

// Training on several tracks: the spare loads the next episode's track, and is kept when the next
// episode is on it.
TEST_F(RotationTest, OnSeveralTracksTheSpareLoadsTheNextEpisodesTrack) {
  TorcsRaceRotation races(race_, 5302, ScrClientConfig{});
  races.setTrack("road/forza");
  races.setSpareTrack("road/street-1");
  races.next();
  ASSERT_EQ(starts(1).size(), 1u);
  races.startSpare();
  EXPECT_EQ(starts(2), (std::vector<std::string>{"5301 road/forza", "5302 road/street-1"}));
  races.setTrack("road/street-1");
  races.setSpareTrack("road/e-track-3");
  races.next();  // the spare holds this track: no start
  EXPECT_EQ(races.config().port, 5302);
  EXPECT_EQ(races.config().track, "road/street-1");
  EXPECT_TRUE(races.race().running());
  races.startSpare();
  EXPECT_EQ(starts(3).back(), "5301 road/e-track-3");
  // Another track than the spare's (a lap check's): the spare is dropped, the race starts now.
  races.setTrack("road/forza");
  races.next();
  EXPECT_EQ(starts(4).back(), "5302 road/forza");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(starts(0).size(), 4u);
  races.stopAll();
}

TEST_F(RotationTest, WithoutASpareEveryRaceStartsWhenItIsNeeded) {
  TorcsRaceRotation races(race_, 0, ScrClientConfig{});
  EXPECT_FALSE(races.hasSpare());
  races.next();
  races.startSpare();               // no spare slot: nothing happens
  ASSERT_EQ(starts(1).size(), 1u);  // (a race stopped before its launcher ran would log nothing)
  races.next();
  EXPECT_EQ(starts(2), (std::vector<std::string>{"5301 road/aalborg", "5301 road/aalborg"}));
  EXPECT_EQ(races.config().port, 5301);
}

TEST_F(RotationTest, RefusesASparePortEqualToTheRaces) {
  EXPECT_THROW(TorcsRaceRotation(race_, 5301, ScrClientConfig{}), std::invalid_argument);
  EXPECT_THROW(TorcsRaceRotation(race_, 70000, ScrClientConfig{}), std::invalid_argument);
}

TEST_F(RotationTest, AnEnvironmentWhoseRacesDieAtStartGivesUpAfterThreeQuickAttempts) {
  // As a torcs-bin that dies while it loads.
  writeLauncher("echo \"$0\" >> " + (dir_ / "starts").string() + "; exit 1");
  TorcsEnvironmentConfig config;
  config.race = race_;
  config.spare_port = 5302;
  TorcsEnvironment env(config);
  float state[kTorcsStateSize];
  const auto start = std::chrono::steady_clock::now();
  try {
    env.reset(0, state);
    FAIL() << "reset succeeded without a simulator";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("ended before it identified"), std::string::npos) << what;
    EXPECT_NE(what.find("does another program hold UDP port 5301?"), std::string::npos) << what;
    EXPECT_NE(what.find("(3 attempts)"), std::string::npos) << what;
  }
  // Each attempt notices the dead race within a round of identification (0.5 s), not after 60 s.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  EXPECT_EQ(starts(3).size(), 3u);
}

TEST(TorcsTrack, OnlyAnInstalledCategoryAndNameIsATrack) {
  const std::string dir = ::testing::TempDir() + "bamddpg_tracks_" + std::to_string(::getpid());
  ASSERT_EQ(std::system(("mkdir -p " + dir + "/road/aalborg").c_str()), 0);
  EXPECT_TRUE(torcsTrackInstalled("road/aalborg", dir));
  EXPECT_FALSE(torcsTrackInstalled("road/nowhere", dir));
  EXPECT_FALSE(torcsTrackInstalled("aalborg", dir));
  EXPECT_FALSE(torcsTrackInstalled("road/", dir));
  EXPECT_FALSE(torcsTrackInstalled("/road/aalborg", dir));
  EXPECT_FALSE(torcsTrackInstalled("road/aalborg/x", dir));
  EXPECT_FALSE(torcsTrackInstalled("road/../road", dir));
  EXPECT_FALSE(torcsTrackInstalled("", dir));
}

TEST(TorcsLaunchSpec, ReadsEachItemAndRefusesWhatIsNotARaceStart) {
  const TorcsLaunchSpec spec = parseTorcsLaunchSpec(
      "dir /data\nlog /w/torcs.log\nresults /w/local/results\ngroup 4242\nenv A=1\nenv B=\narg /bin/torcs-bin\narg -l\n"
      "arg \n");
  EXPECT_EQ(spec.dir, "/data");
  EXPECT_EQ(spec.log, "/w/torcs.log");
  EXPECT_EQ(spec.results, "/w/local/results");
  EXPECT_EQ(spec.group, 4242);
  EXPECT_EQ(spec.env, (std::vector<std::string>{"A=1", "B="}));
  EXPECT_EQ(spec.args, (std::vector<std::string>{"/bin/torcs-bin", "-l", ""}));
  const std::string whole = "dir /d\nlog /l\ngroup 77\narg x\n";
  EXPECT_EQ(parseTorcsLaunchSpec(whole).args, std::vector<std::string>{"x"});
  for (const std::string& bad : std::vector<std::string>{
           "", "dir /d\nlog /l\ngroup 77\n", "log /l\ngroup 77\narg x\n", "dir /d\ngroup 77\narg x\n",
           "dir /d\nlog /l\narg x\n", whole + "env NOVALUE\n", whole + "env =1\n", whole + "warning: disk full\n",
           "dir\n" + whole, "dir /d\nlog /l\ngroup 77\narg \n", whole + "group 1\n", whole + "group 12x\n",
           whole + "group 99999999999\n"}) {
    EXPECT_THROW(parseTorcsLaunchSpec(bad), std::runtime_error) << bad;
  }
}

TEST_F(RotationTest, ALauncherThatCannotPrepareTheRaceIsReportedWithItsMessage) {
  std::ofstream(dir_ / "race.sh") << "echo 'torcs_race: no track road/nowhere' >&2\nexit 1\n";
  TorcsRace race(race_);
  try {
    race.start();
    FAIL() << "a race started without its files";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("could not prepare the race on port 5301: torcs_race: no track road/nowhere"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(race.running());
}

TEST_F(RotationTest, ALauncherKilledBetweenRacesIsReplacedAtTheNextStart) {
  TorcsRace race(race_);
  race.start();
  ASSERT_EQ(starts(1).size(), 1u);
  race.stop();
  // As a real launcher's guard would, the group's placeholder goes with it.
  int launcher = 0, holder = 0;
  ASSERT_TRUE(std::ifstream(dir_ / "launcher.pid") >> launcher);
  ASSERT_TRUE(std::ifstream(dir_ / "holder.pid") >> holder);
  ASSERT_EQ(::kill(launcher, SIGKILL), 0);
  ASSERT_EQ(::kill(holder, SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  race.start();
  EXPECT_EQ(starts(2).size(), 2u);
  EXPECT_TRUE(race.running());
}

// Each set of races answers its own id, which no other process can foresee; an id the SCR init
// could not carry is refused.
TEST_F(RotationTest, EachRotationHasARandomScrIdAndABadIdIsRefused) {
  const std::string a = randomScrId(), b = randomScrId();
  EXPECT_NE(a, b);
  ASSERT_EQ(a.size(), std::string("bamddpg-").size() + 16) << a;
  EXPECT_EQ(a.rfind("bamddpg-", 0), 0u) << a;
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef", 8), std::string::npos) << a;
  race_.client_id = a;
  EXPECT_NO_THROW(race_.validate());
  for (const char* bad : {"", "SCR(init", "two words"}) {
    race_.client_id = bad;
    try {
      race_.validate();
      ADD_FAILURE() << "'" << bad << "' was taken";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("client_id"), std::string::npos) << e.what();
    }
  }
}
