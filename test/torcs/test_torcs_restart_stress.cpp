// Three threads each ask their own torcs_bridge_node for 200 new races, side by side, through
// RosTorcsEnvironment::reset as the trainer's environment threads do between episodes: every
// restart must be answered, name a new race and bring that race's first packet. Prints restarts
// asked, done and lost, and the slowest. (test_ros_torcs_environment does the same thousands of
// times against stand-in bridges.)
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "ros_torcs_environment.h"

namespace {

constexpr int kEnvironments = 3;
constexpr int kRestarts = 200;

struct Tally {
  int done = 0;
  int lost = 0;     // reset() threw: no answer, refused, or no first packet
  int not_new = 0;  // a race not after the last one
  double slowest_s = 0.0;
  std::string first_error;
};

Tally restartMany(ros::NodeHandle& nh, const std::string& ns) {
  bamddpg::nodes::RosTorcsEnvironment env(nh, ns, bamddpg::TorcsTaskConfig{}, 10.0, 60.0);
  bamddpg::Scalar state[bamddpg::kTorcsStateSize];
  Tally tally;
  uint32_t last_race = 0;
  for (int k = 0; k < kRestarts && ros::ok(); ++k) {
    const auto start = std::chrono::steady_clock::now();
    try {
      env.reset(0, state);
    } catch (const std::runtime_error& e) {
      if (tally.lost++ == 0) tally.first_error = "restart " + std::to_string(k) + ": " + e.what();
      continue;
    }
    tally.slowest_s =
        std::max(tally.slowest_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    ++tally.done;
    if (env.race() <= last_race) ++tally.not_new;
    last_race = env.race();
  }
  return tally;
}

}  // namespace

TEST(TorcsRestartStress, ThreeThreadsRestartTheirBridges200TimesEach) {
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  std::vector<Tally> tallies(kEnvironments);
  std::vector<std::thread> threads;
  for (int k = 0; k < kEnvironments; ++k) {
    threads.emplace_back([&, k] { tallies[static_cast<size_t>(k)] = restartMany(nh, "/env" + std::to_string(k)); });
  }
  for (auto& t : threads) t.join();
  Tally all;
  for (int k = 0; k < kEnvironments; ++k) {
    const Tally& t = tallies[static_cast<size_t>(k)];
    EXPECT_EQ(t.lost, 0) << "/env" << k << ": " << t.first_error;
    all.done += t.done;
    all.lost += t.lost;
    all.not_new += t.not_new;
    all.slowest_s = std::max(all.slowest_s, t.slowest_s);
  }
  std::printf(
      "restart stress: %d threads x %d restarts: %d done, %d lost, %d not a new race; the slowest took %.2f s\n",
      kEnvironments, kRestarts, all.done, all.lost, all.not_new, all.slowest_s);
  EXPECT_EQ(all.done, kEnvironments * kRestarts);
  EXPECT_EQ(all.not_new, 0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_torcs_restart_stress");
  return RUN_ALL_TESTS();
}
