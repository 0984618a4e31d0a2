// torcs_bridge_node against a misbehaving SCR server of our own: identification, every packet
// published as a CarState in SI units, the command for that very packet sent back with automatic
// gears, garbage / truncated / oversized / foreign packets skipped and counted, stale and NaN
// commands refused, a silent driver, restart through the service, the server's shutdown, and all
// of it in the diagnostics.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "../common/small_ensemble.h"
#include "../common/udp_peer.h"
#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/CarStep.h"
#include "bamddpg/RestartRace.h"
#include "bamddpg/envs/torcs/scr_protocol.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/run_settings.h"
#include "test_helpers.h"

using bamddpg_test::UdpPeer;
using bamddpg_test::waitUntil;

namespace {

std::string sensorPacket(double speed_kmh, double cur_lap_time) {
  bamddpg::ScrSensors s;
  s.speed_x = speed_kmh / bamddpg::kKmhPerMs;
  s.cur_lap_time = cur_lap_time;
  s.track.fill(50.0);
  s.track_pos = 0.25;
  return bamddpg::formatScrSensors(s);
}

class BridgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(server_.bound()) << "port 3191 is taken";
    state_sub_ = nh_.subscribe("/bridge_test/car_state", 100, &BridgeTest::onState, this);
    step_sub_ = nh_.subscribe("/bridge_test/car_step", 100, &BridgeTest::onStep, this);
    diagnostics_sub_ = nh_.subscribe("/diagnostics", 10, &BridgeTest::onDiagnostics, this);
    command_pub_ = nh_.advertise<bamddpg::CarCommand>("/bridge_test/car_command", 10);
    spinner_.start();
    ASSERT_TRUE(
        waitUntil([&] { return command_pub_.getNumSubscribers() > 0 && state_sub_.getNumPublishers() > 0; }, 20.0));
  }

  void onState(const bamddpg::CarState::ConstPtr& state) {
    std::lock_guard<std::mutex> lock(mutex_);
    states_.push_back(*state);
  }
  void onStep(const bamddpg::CarStep::ConstPtr& step) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<uint32_t> steps;
    for (const auto& state : step->states) steps.push_back(state.step);
    if (!step->states.empty()) car_steps_.emplace_back(step->states.front().race, steps);
  }
  // The steps of each CarStep of `race`, the repeats of a step kept once.
  std::vector<std::vector<uint32_t>> carSteps(uint32_t race) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::vector<uint32_t>> out;
    for (const auto& step : car_steps_) {
      if (step.first == race && (out.empty() || out.back() != step.second)) out.push_back(step.second);
    }
    return out;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& array) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : array->status) {
      if (status.name.find("SCR link") == std::string::npos) continue;
      for (const auto& kv : status.values) diagnostics_[kv.key] = std::stod(kv.value);
    }
  }
  // The first state for (race, step) once it arrived.
  bool stateFor(uint32_t race, uint32_t step, bamddpg::CarState& out) {
    return waitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          for (const auto& s : states_) {
            if (s.race == race && s.step == step) {
              out = s;
              return true;
            }
          }
          return false;
        },
        5.0);
  }
  void command(uint32_t race, uint32_t step, double steer, double throttle, double brake, uint32_t hold = 0) {
    bamddpg::CarCommand c;
    c.hold = hold;
    c.race = race;
    c.step = step;
    c.steer = steer;
    c.throttle = throttle;
    c.brake = brake;
    command_pub_.publish(c);
  }
  // The next datagram from the bridge that is not an identification request.
  std::string nextCommand() {
    for (int i = 0; i < 50; ++i) {
      const std::string packet = server_.receive();
      if (packet.rfind("SCR(init", 0) != 0) return packet;
    }
    return "";
  }
  bamddpg::ScrCommand nextParsedCommand() {
    const std::string reply = nextCommand();
    return bamddpg::parseScrCommand(reply.data(), reply.size());
  }
  double diagnostic(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = diagnostics_.find(key);
    return it == diagnostics_.end() ? -1.0 : it->second;
  }

  ros::NodeHandle nh_;
  UdpPeer server_{3191};
  UdpPeer stranger_;
  ros::Subscriber state_sub_, step_sub_, diagnostics_sub_;
  ros::Publisher command_pub_;
  ros::AsyncSpinner spinner_{2};
  std::mutex mutex_;
  std::vector<bamddpg::CarState> states_;
  std::vector<std::pair<uint32_t, std::vector<uint32_t>>> car_steps_;  // race, the steps in each CarStep
  std::map<std::string, double> diagnostics_;
};

TEST_F(BridgeTest, DrivesAMisbehavingServerAndCountsEverything) {
  bamddpg_test::DiagnosticsWatch rate(nh_, "torcs_bridge: SCR link car_state topic status");
  // Identification with the configured angles; the server answers the second init only.
  std::string init = server_.receive();
  ASSERT_EQ(init.rfind("SCR(init -90 -75 -60", 0), 0u) << init;
  init = server_.receive();
  ASSERT_EQ(init.rfind("SCR(init", 0), 0u) << init;
  server_.answer("***identified***");
  const int bridge_port = server_.senderPort();

  // A packet becomes a CarState (km/h -> m/s); the command for it goes back with the gear.
  server_.answer(sensorPacket(72.0, 1.0));
  bamddpg::CarState state;
  ASSERT_TRUE(stateFor(1, 0, state));
  EXPECT_NEAR(state.speed_x, 20.0, 1e-9);
  EXPECT_DOUBLE_EQ(state.track_pos, 0.25);
  EXPECT_DOUBLE_EQ(state.track[9], 50.0);
  command(1, 0, 0.25, 0.5, 0.0);
  std::string reply = nextCommand();
  bamddpg::ScrCommand sent = bamddpg::parseScrCommand(reply.data(), reply.size());
  EXPECT_DOUBLE_EQ(sent.steer, 0.25);
  EXPECT_DOUBLE_EQ(sent.accel, 0.5);
  EXPECT_EQ(sent.gear, bamddpg::automaticGear(20.0));
  EXPECT_EQ(sent.gear, 2) << "72 km/h";

  // Garbage, a truncated and an oversized packet, and a well-formed one from a stranger: skipped.
  server_.answer("this is not a packet");
  server_.answer(sensorPacket(10, 1.02).substr(0, 80));
  server_.answer(std::string(5000, '('));
  stranger_.sendTo(bridge_port, sensorPacket(999, 1.02));
  server_.answer(sensorPacket(36.0, 1.02));
  ASSERT_TRUE(stateFor(1, 1, state));
  EXPECT_NEAR(state.speed_x, 10.0, 1e-9) << "only the server's well-formed packet counts";
  // A command for another race and a NaN one are refused; the one for this packet is sent.
  command(7, 1, -1.0, 1.0, 1.0);
  command(1, 1, std::nan(""), 1.0, 0.0);
  ros::WallDuration(0.1).sleep();
  command(1, 1, -0.5, 0.0, 0.75);
  reply = nextCommand();
  sent = bamddpg::parseScrCommand(reply.data(), reply.size());
  EXPECT_DOUBLE_EQ(sent.steer, -0.5);
  EXPECT_DOUBLE_EQ(sent.brake, 0.75);

  // A silent driver: after command_timeout (0.5 s) the car goes on with the last command.
  const ros::WallTime asked = ros::WallTime::now();
  server_.answer(sensorPacket(36.0, 1.04));
  reply = nextCommand();
  EXPECT_GE((ros::WallTime::now() - asked).toSec(), 0.45);
  sent = bamddpg::parseScrCommand(reply.data(), reply.size());
  EXPECT_DOUBLE_EQ(sent.steer, -0.5);

  // Restart through the service: the bridge asks the server (meta 1), then identifies again.
  ros::ServiceClient restart = nh_.serviceClient<bamddpg::RestartRace>("/bridge_test/restart_race");
  ASSERT_TRUE(restart.waitForExistence(ros::Duration(5.0)));
  auto restarted = std::async(std::launch::async, [&] {
    bamddpg::RestartRace srv;
    return restart.call(srv) && srv.response.success ? srv.response.race : 0u;
  });
  reply = nextCommand();
  EXPECT_TRUE(bamddpg::parseScrCommand(reply.data(), reply.size()).meta) << reply;
  init = server_.receive();
  ASSERT_EQ(init.rfind("SCR(init", 0), 0u) << init;
  server_.answer("***identified***");
  EXPECT_EQ(restarted.get(), 2u);
  server_.answer(sensorPacket(0.0, -0.5));
  ASSERT_TRUE(stateFor(2, 0, state)) << "a new race counts its steps from 0";
  command(2, 0, 0.0, 1.0, 0.0, 2);
  reply = nextCommand();
  sent = bamddpg::parseScrCommand(reply.data(), reply.size());
  EXPECT_DOUBLE_EQ(sent.accel, 1.0);
  EXPECT_EQ(sent.gear, 1);
  EXPECT_EQ(sent.hold, 0) << "a server the bridge does not launch is not asked to hold";
  // That command holds for steps 1 and 2, which the bridge answers at once; step 3 awaits a
  // command of its own. car_step carries each command's packets together: [0], then [1, 2, 3].
  for (int held = 1; held <= 2; ++held) {
    server_.answer(sensorPacket(10.0, -0.5 + 0.02 * held));
    EXPECT_DOUBLE_EQ(nextParsedCommand().accel, 1.0);
  }
  server_.answer(sensorPacket(10.0, -0.44));
  ASSERT_TRUE(stateFor(2, 3, state));
  ASSERT_TRUE(waitUntil([&] { return carSteps(2).size() == 2; }, 5.0));
  EXPECT_EQ(carSteps(2), (std::vector<std::vector<uint32_t>>{{0}, {1, 2, 3}}));
  command(2, 3, 0.0, 0.5, 0.0);
  EXPECT_DOUBLE_EQ(nextParsedCommand().accel, 0.5);

  // The server shuts the race down: the bridge identifies again and waits for the next one.
  server_.answer("***shutdown***");
  init = server_.receive();
  EXPECT_EQ(init.rfind("SCR(init", 0), 0u) << init;

  ASSERT_TRUE(waitUntil([&] { return diagnostic("server shutdowns") >= 1.0; }, 5.0));
  EXPECT_EQ(diagnostic("bad packets"), 3.0);
  EXPECT_EQ(diagnostic("foreign packets"), 1.0);
  EXPECT_EQ(diagnostic("stale commands"), 1.0);
  EXPECT_EQ(diagnostic("invalid commands"), 1.0);
  EXPECT_EQ(diagnostic("late commands"), 1.0);
  EXPECT_EQ(diagnostic("sensor packets"), 7.0);
  EXPECT_EQ(diagnostic("commands sent"), 6.0);
  EXPECT_EQ(diagnostic("held commands"), 2.0);
  EXPECT_EQ(diagnostic("identifications"), 2.0);
  // The packet rate: diagnostic_updater's frequency status of car_state.
  ASSERT_TRUE(waitUntil([&] { return rate.value("Events since startup") == "7"; }, 5.0))
      << "car_state events: " << rate.value("Events since startup");
  EXPECT_NE(rate.value("Actual frequency (Hz)"), "");
}

// Shutdown under a flood of packets, with restart requests waiting for a race that never comes:
// the node ends within 2 s of SIGINT, and while the requests wait its diagnostics go on.
TEST(BridgeShutdown, EndsWithinTwoSecondsUnderAFloodWhileRestartsWait) {
  UdpPeer server(3189);
  UdpPeer stranger;
  ASSERT_TRUE(server.bound()) << "port 3189 is taken";
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  bamddpg_test::DiagnosticsWatch link(nh, "flood_bridge: SCR link");
  auto node = bamddpg_test::spawn(
      {std::string(BAMDDPG_NODE_DIR) + "/torcs_bridge_node", "__name:=flood_bridge", "__ns:=/flood_test"},
      "/tmp/bamddpg_bridge_flood_test.log");
  // A failed assertion must not leave the node running.
  struct Reaper {
    bamddpg_test::Child& child;
    bool done = false;
    ~Reaper() {
      if (!done) child.wait(0.0);
    }
  } reaper{node};
  std::string init;
  for (int i = 0; i < 20 && init.rfind("SCR(init", 0) != 0; ++i) init = server.receive();
  ASSERT_EQ(init.rfind("SCR(init", 0), 0u) << node.output();
  server.answer("***identified***");
  const int bridge_port = server.senderPort();
  ros::ServiceClient restart = nh.serviceClient<bamddpg::RestartRace>("/flood_test/restart_race");
  ASSERT_TRUE(restart.waitForExistence(ros::Duration(10.0)));
  std::atomic<bool> flooding{true};
  std::thread flood([&] {
    const std::string packet = sensorPacket(10.0, 1.0);
    while (flooding) {
      stranger.sendTo(bridge_port, packet);
      server.sendTo(bridge_port, "(((not a packet");
    }
  });
  // Two restarts: the server never identifies again, so both wait (the second behind the first).
  std::vector<std::future<bool>> restarts;
  for (int i = 0; i < 2; ++i) {
    restarts.push_back(std::async(std::launch::async, [&] {
      bamddpg::RestartRace srv;
      ros::ServiceClient client = nh.serviceClient<bamddpg::RestartRace>("/flood_test/restart_race");
      return client.call(srv) && srv.response.success;
    }));
  }
  // (No ASSERT from here on: the flood thread must be joined.)
  const bool reported = waitUntil([&] { return link.value("foreign packets") != ""; }, 10.0);
  EXPECT_TRUE(reported) << "no diagnostics from the bridge";
  const long before = reported ? std::stol(link.value("foreign packets")) : 0;
  ros::WallDuration(2.5).sleep();
  const long after = reported ? std::stol(link.value("foreign packets")) : 0;
  EXPECT_GT(after, before) << "the diagnostics stopped while the restarts waited";
  const ros::WallTime interrupted = ros::WallTime::now();
  node.interrupt();
  const int code = node.wait(10.0);
  reaper.done = true;
  const double took = (ros::WallTime::now() - interrupted).toSec();
  flooding = false;
  flood.join();
  std::printf(
      "bridge shutdown under a flood with 2 restarts waiting: exit code %d after %.2f s (foreign packets "
      "counted: %ld)\n",
      code, took, after);
  EXPECT_EQ(code, 0) << node.output();
  EXPECT_LT(took, 2.0);
  for (auto& r : restarts) EXPECT_FALSE(r.get()) << "no race was identified, so no restart succeeded";
}

// A bridge given the checkpoint its car is driven with (policy_checkpoint, as drive_torcs.launch
// gives it) asks the server for the track sensor angles that file's policy stores, whatever its
// track_angles parameter says.
TEST(BridgePolicyCheckpoint, AsksForTheAnglesTheCheckpointStores) {
  UdpPeer server(3187);
  ASSERT_TRUE(server.bound()) << "port 3187 is taken";
  bamddpg::TorcsTaskConfig trained;
  trained.track_angles = {-90, -60, -45, -30, -20, -15, -10, -5, -2, 0, 2, 5, 10, 15, 20, 30, 45, 60, 90};
  const std::string path = "/tmp/bamddpg_bridge_policy_test.ckpt";
  bamddpg::saveActors(
      path, bamddpg::Ensemble(bamddpg_test::smallEnsemble(2, trained.stateSize(), bamddpg::kTorcsActionSize, 8)),
      bamddpg::torcsPolicySettings(trained));
  auto node = bamddpg_test::spawn({std::string(BAMDDPG_NODE_DIR) + "/torcs_bridge_node", "__name:=policy_bridge",
                                   "__ns:=/policy_test", "_policy_checkpoint:=" + path},
                                  "/tmp/bamddpg_bridge_policy_test.log");
  std::string init;
  for (int i = 0; i < 20 && init.rfind("SCR(init", 0) != 0; ++i) init = server.receive();
  EXPECT_EQ(init.rfind("SCR(init -90 -60 -45 -30 -20 -15 -10 -5 -2 0 2 5 10 15 20 30 45 60 90)", 0), 0u)
      << init << "\n"
      << node.output();
  node.interrupt();
  EXPECT_EQ(node.wait(10.0), 0) << node.output();
  EXPECT_NE(node.output().find("the angles " + path + " stores (parameter track_angles: [-90, -75, -60"),
            std::string::npos)
      << node.output();
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_torcs_bridge");
  return RUN_ALL_TESTS();
}
