// RosTorcsEnvironment against stand-in bridges (a restart_race service and a car_step topic): a
// race whose first state is not finite is replaced by another, and a bridge that only ever sends
// such states is reported after three races, instead of a NaN reaching TorcsTask, which would end
// the whole training run (a stand-in in this process). And six environment threads restart their
// own stand-ins (other processes, as bridges are) thousands of times side by side: not one
// restart may be lost.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "../../src/nodes/ros_torcs_environment.h"
#include "bamddpg/RestartRace.h"

namespace {

// restart_race answers race n and, before it answers, publishes race n's first state: not finite
// (speed_x NaN) for the first `broken_races` races.
class StandInBridge {
 public:
  // `latch`: the first race's state also reaches a subscriber that connects after it was sent.
  StandInBridge(ros::NodeHandle& nh, const std::string& ns, int broken_races, bool latch = false)
      : broken_races_(broken_races) {
    state_pub_ = nh.advertise<bamddpg::CarStep>(ns + "/car_step", 10, latch);
    restart_srv_ = nh.advertiseService(ns + "/restart_race", &StandInBridge::onRestart, this);
  }
  int races() const { return races_; }
  uint32_t subscribers() const { return state_pub_.getNumSubscribers(); }

 private:
  bool onRestart(bamddpg::RestartRace::Request&, bamddpg::RestartRace::Response& response) {
    ++races_;
    bamddpg::CarState state;
    state.race = static_cast<uint32_t>(races_);
    state.step = 0;
    state.cur_lap_time = -1.0;
    state.fuel = 94.0;
    state.speed_x = races_ <= broken_races_ ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    for (double& edge : state.track) edge = 10.0;
    bamddpg::CarStep step;
    step.header = state.header;
    step.states.push_back(state);
    state_pub_.publish(step);
    response.success = true;
    response.race = state.race;
    response.message = "race " + std::to_string(races_);
    return true;
  }

  int broken_races_;
  int races_ = 0;
  ros::Publisher state_pub_;
  ros::ServiceServer restart_srv_;
};

void waitForSubscriber(const StandInBridge& bridge) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(10.0);
  while (bridge.subscribers() == 0 && ros::WallTime::now() < deadline) ros::WallDuration(0.01).sleep();
  ASSERT_GT(bridge.subscribers(), 0u);
}

}  // namespace

TEST(RosTorcsEnvironment, ARaceWhoseFirstStateIsNotFiniteIsReplacedByAnother) {
  ros::NodeHandle nh;
  StandInBridge bridge(nh, "/nan_once", 1);
  bamddpg::nodes::RosTorcsEnvironment env(nh, "/nan_once", bamddpg::TorcsTaskConfig{}, 5.0, 5.0);
  waitForSubscriber(bridge);
  bamddpg::Scalar state[bamddpg::kTorcsStateSize];
  ASSERT_NO_THROW(env.reset(0, state));
  EXPECT_EQ(bridge.races(), 2) << "the broken race is left for the next one";
  EXPECT_EQ(env.nonFiniteStates(), 1u) << "counted for the trainer's diagnostics";
  for (bamddpg::Scalar v : state) EXPECT_TRUE(std::isfinite(v));
}

TEST(RosTorcsEnvironment, ABridgeSendingOnlyNonFiniteFirstStatesIsReportedAfterThreeRaces) {
  ros::NodeHandle nh;
  StandInBridge bridge(nh, "/nan_always", 1000);
  bamddpg::nodes::RosTorcsEnvironment env(nh, "/nan_always", bamddpg::TorcsTaskConfig{}, 5.0, 5.0);
  waitForSubscriber(bridge);
  bamddpg::Scalar state[bamddpg::kTorcsStateSize];
  try {
    env.reset(0, state);
    ADD_FAILURE() << "a NaN first state was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a finite one"), std::string::npos) << e.what();
  }
  EXPECT_EQ(bridge.races(), 3);
  EXPECT_EQ(env.nonFiniteStates(), 3u);
}

// The .test's stand-in nodes, /stress0 ... /stress5.
constexpr int kStressEnvironments = 6;
constexpr int kStressRestarts = 15000;

TEST(RosTorcsEnvironment, SixThreadsRestartTheirBridgesSideBySideAndLoseNoRestart) {
  ros::NodeHandle nh;
  std::vector<int> lost(kStressEnvironments, 0), done(kStressEnvironments, 0);
  std::vector<std::string> first_error(kStressEnvironments);
  std::vector<std::thread> threads;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < kStressEnvironments; ++k) {
    threads.emplace_back([&, k] {
      bamddpg::nodes::RosTorcsEnvironment env(nh, "/stress" + std::to_string(k), bamddpg::TorcsTaskConfig{}, 10.0,
                                              30.0);
      bamddpg::Scalar state[bamddpg::kTorcsStateSize];
      for (int n = 0; n < kStressRestarts; ++n) {
        try {
          env.reset(0, state);
          ++done[static_cast<size_t>(k)];
        } catch (const std::runtime_error& e) {
          if (lost[static_cast<size_t>(k)]++ == 0) first_error[static_cast<size_t>(k)] = e.what();
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int all_lost = 0, all_done = 0;
  for (int k = 0; k < kStressEnvironments; ++k) {
    all_lost += lost[static_cast<size_t>(k)];
    all_done += done[static_cast<size_t>(k)];
    EXPECT_EQ(lost[static_cast<size_t>(k)], 0) << "/stress" << k << ": " << first_error[static_cast<size_t>(k)];
  }
  std::printf("restart stress: %d threads x %d restarts in %.1f s: %d done, %d lost\n", kStressEnvironments,
              kStressRestarts, seconds, all_done, all_lost);
}

// The fault the persistent connection avoids, measured: the same stand-ins called directly by
// six threads, on a connection per call and then on one connection each. roscpp loses calls of
// the first kind now and then (a count printed, not asserted: it is roscpp's); none of the
// second once the connection has answered (a lost first call, which RosTorcsEnvironment makes
// again on another connection, is counted apart).
struct CallsLost {
  int calls = 0;
  int first_calls = 0;  // persistent: the first call on a connection
};

CallsLost callsLost(bool persistent, int calls_per_thread) {
  std::vector<CallsLost> lost(kStressEnvironments);
  std::vector<std::thread> threads;
  for (int k = 0; k < kStressEnvironments; ++k) {
    threads.emplace_back([&, k] {
      ros::NodeHandle nh;
      const std::string service = "/stress" + std::to_string(k) + "/restart_race";
      ros::ServiceClient client = nh.serviceClient<bamddpg::RestartRace>(service, persistent);
      client.waitForExistence(ros::Duration(30.0));
      bool answered_once = false;
      for (int n = 0; n < calls_per_thread; ++n) {
        bamddpg::RestartRace restart;
        if (client.call(restart)) {
          answered_once = true;
        } else if (persistent && !answered_once) {
          ++lost[static_cast<size_t>(k)].first_calls;
          client = nh.serviceClient<bamddpg::RestartRace>(service, true);
        } else {
          ++lost[static_cast<size_t>(k)].calls;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  CallsLost all;
  for (const CallsLost& l : lost) {
    all.calls += l.calls;
    all.first_calls += l.first_calls;
  }
  return all;
}

TEST(RosTorcsEnvironment, RoscppLosesCallsOnConnectionsOfTheirOwnNotOnPersistentOnes) {
  constexpr int kCalls = 5000;
  const CallsLost per_call = callsLost(false, kCalls);
  const CallsLost persistent = callsLost(true, kCalls);
  std::printf(
      "restart_race calls from %d threads, %d each: a connection per call lost %d; one persistent connection "
      "each lost %d (and %d first calls)\n",
      kStressEnvironments, kCalls, per_call.calls, persistent.calls, persistent.first_calls);
  EXPECT_EQ(persistent.calls, 0);
}

int main(int argc, char** argv) {
  // The .test starts this program as a stand-in bridge too: --stand-in NAMESPACE.
  if (argc >= 3 && std::string(argv[1]) == "--stand-in") {  // roslaunch adds __name:= and __log:=
    ros::init(argc, argv, "stand_in", ros::init_options::AnonymousName);
    ros::NodeHandle nh;
    StandInBridge bridge(nh, argv[2], 0, true);
    ros::spin();
    return 0;
  }
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_ros_torcs_environment");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
