// torcs-bin SIGKILLed 10 times under trainer_node, which learns over ROS from torcs_bridge_node
// (active and spare races alike, at moments from a seeded schedule): the bridge must notice each
// death, start a new race and go on; the trainer must take the cut as the end of its episode and
// go on training. The in-process counterpart is TorcsFaults in test_torcs_robot.cpp. Prints faults
// injected / recovered / lost.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "../common/processes.h"
#include "../ros/test_helpers.h"
#include "bamddpg/EpisodeSummary.h"

using bamddpg_test::DiagnosticsWatch;
using bamddpg_test::waitUntil;

namespace {

constexpr int kKills = 10;
// The bridge's races in the .test: every torcs-bin started for one of these ports is its.
const std::vector<std::string> kPorts = {"3195", "3295"};

// The torcs-bin processes of `ports` (torcs_race.sh hands the port to the robot module as
// BAMDDPG_SCR_PORT), so that races of anything else on this machine are spared.
std::vector<pid_t> torcsOfPorts(const std::vector<std::string>& ports) {
  std::vector<pid_t> found;
  for (const std::string& port : ports) {
    for (const bamddpg_test::ProcessInfo& p :
         bamddpg_test::processesWithVariable("BAMDDPG_SCR_PORT=" + port, "torcs-bin")) {
      found.push_back(p.pid);
    }
  }
  return found;
}

int numberOr(const std::string& text, int fallback) { return text.empty() ? fallback : std::stoi(text); }

}  // namespace

TEST(TorcsFaultsOverRos, TrainingGoesOnWhileTorcsIsKilledTenTimes) {
  ros::NodeHandle nh;
  bamddpg_test::MessageLog<bamddpg::EpisodeSummary> episodes(nh, "/trainer/episode");
  DiagnosticsWatch link(nh, "SCR link");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const auto episodesSoFar = [&] { return episodes.size(); };
  ASSERT_TRUE(waitUntil([&] { return episodesSoFar() >= 1; }, 120.0)) << "the trainer did not finish an episode";

  // Each pause is longer than a race start, so that kills meet races being driven as well as
  // races loading.
  std::mt19937 schedule(1215);
  std::uniform_int_distribution<int> pause_ms(3000, 6000);
  int injected = 0;
  size_t episodes_at_last_kill = 0;
  for (int attempt = 0; injected < kKills && attempt < 4 * kKills; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(schedule)));
    const std::vector<pid_t> victims = torcsOfPorts(kPorts);
    for (pid_t pid : victims) ::kill(pid, SIGKILL);
    if (victims.empty()) continue;
    ++injected;
    episodes_at_last_kill = episodesSoFar();
    std::fprintf(stderr, "kill %d: %zu torcs-bin, after %zu episodes\n", injected, victims.size(),
                 episodes_at_last_kill);
  }
  const bool went_on = waitUntil([&] { return episodesSoFar() >= episodes_at_last_kill + 2; }, 120.0);
  const int deaths = numberOr(link.value("simulator deaths"), 0);
  const int races = numberOr(link.value("races started"), 0);
  std::printf(
      "faults injected: %d torcs-bin kills; the bridge saw %d simulator deaths and started %d races; "
      "episodes trained: %zu; training went on after the last kill: %s\n",
      injected, deaths, races, episodesSoFar(), went_on ? "yes" : "no");
  EXPECT_EQ(injected, kKills);
  EXPECT_TRUE(went_on) << "the trainer did not finish two episodes after the last kill";
  EXPECT_GE(deaths, 1) << "no kill met the race being driven";
  const std::vector<bamddpg::EpisodeSummary> trained = episodes.messages();
  for (const auto& e : trained) EXPECT_TRUE(std::isfinite(e.total_reward)) << "episode " << e.episode;
  for (size_t k = 1; k < trained.size(); ++k) {
    EXPECT_EQ(trained[k].episode, trained[k - 1].episode + 1) << "an episode was lost or repeated";
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_torcs_kills_over_ros");
  return RUN_ALL_TESTS();
}
