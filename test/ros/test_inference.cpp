// rostest of inference_node: the command it publishes is the mean of the members' actions of the
// checkpoint it loaded, the spread holds every member's action and their standard deviation, and
// its diagnostics count what it answered and refused, and diagnostic_aggregator files them under
// Driving (config/diagnostics.yaml). And of torcs_inference_node: every packet answered for its
// race and step, a new aggregated action every action_repeat packets, non-finite sensors refused.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <atomic>
#include <cmath>
#include <mutex>

#include "../../src/nodes/car_state_conversions.h"
#include "../common/small_ensemble.h"
#include "bamddpg/ActionSpread.h"
#include "bamddpg/ArmCommand.h"
#include "bamddpg/ArmObservation.h"
#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/run_settings.h"
#include "test_helpers.h"

namespace {

using bamddpg_test::waitUntil;

bamddpg::EnsembleConfig armEnsemble() {
  bamddpg::EnsembleConfig c;
  c.members = 4;
  c.threads = 1;
  c.seed = 21;
  c.member.state_size = 7;
  c.member.action_size = 2;
  c.member.actor_hidden = {32, 32};
  c.member.critic_hidden = {32, 32};
  return c;
}

}  // namespace

TEST(Inference, PublishesTheMeanOfTheMembersAndTheirSpread) {
  bamddpg::Ensemble ensemble(armEnsemble());
  // Spread the members apart (the last layer starts within +-3e-3).
  for (int i = 0; i < ensemble.size(); ++i) ensemble.member(i).actor().params() *= 8.0f;
  const std::string path = "/tmp/bamddpg_inference_test.ckpt";
  bamddpg::saveCheckpoint(path, ensemble);

  auto node = bamddpg_test::spawn(
      {std::string(BAMDDPG_NODE_DIR) + "/inference_node", "__name:=inference", "_checkpoint:=" + path,
       "observation:=/inf/observation", "command:=/inf/command", "spread:=/inf/spread"},
      "/tmp/bamddpg_inference_test.log");
  ros::NodeHandle nh;
  bamddpg_test::DiagnosticsWatch diagnostics(nh, "inference: Inference");
  bamddpg_test::DiagnosticsWatch aggregated(nh, "/Driving/inference: Inference", "/diagnostics_agg");
  bamddpg_test::DiagnosticsWatch simulators(nh, "/Simulators", "/diagnostics_agg");
  bamddpg_test::DiagnosticsWatch training(nh, "/Training", "/diagnostics_agg");
  std::mutex mutex;
  std::vector<bamddpg::ArmCommand> commands;
  std::vector<bamddpg::ActionSpread> spreads;
  auto command_sub = nh.subscribe<bamddpg::ArmCommand>("/inf/command", 10, [&](const bamddpg::ArmCommand::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    commands.push_back(*m);
  });
  auto spread_sub =
      nh.subscribe<bamddpg::ActionSpread>("/inf/spread", 10, [&](const bamddpg::ActionSpread::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        spreads.push_back(*m);
      });
  auto obs_pub = nh.advertise<bamddpg::ArmObservation>("/inf/observation", 10);
  ASSERT_TRUE(waitUntil(
      [&] {
        return obs_pub.getNumSubscribers() > 0 && command_sub.getNumPublishers() > 0 &&
               spread_sub.getNumPublishers() > 0;
      },
      20))
      << node.output();

  const std::vector<std::vector<float>> states = {{0, 0.1f, -0.2f, 0.3f, 0.4f, -0.5f, 0.25f},
                                                  {1, -0.3f, 0.2f, 0.0f, -0.1f, 0.2f, -0.4f}};
  for (size_t k = 0; k < states.size(); ++k) {
    bamddpg::ArmObservation obs;
    obs.state = states[k];
    obs.step = static_cast<uint32_t>(10 + k);
    obs_pub.publish(obs);
    ASSERT_TRUE(waitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(mutex);
          return commands.size() > k && spreads.size() > k;
        },
        5));
  }
  // A malformed observation is refused, not answered.
  bamddpg::ArmObservation bad;
  bad.state = {1, 2, 3};
  obs_pub.publish(bad);
  ros::WallDuration(0.3).sleep();

  // Its diagnostics count both (published once a second).
  EXPECT_TRUE(waitUntil([&] { return diagnostics.value("observations refused") == "1"; }, 5));
  EXPECT_EQ(diagnostics.value("observations answered"), "2");
  EXPECT_NE(diagnostics.value("answer latency max (ms)"), "");
  EXPECT_TRUE(waitUntil([&] { return aggregated.value("observations refused") == "1"; }, 5))
      << "diagnostic_aggregator did not file the node under Driving";
  EXPECT_TRUE(simulators.seen() && training.seen()) << "the other groups of config/diagnostics.yaml are missing";
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(commands.size(), 2u);
  for (size_t k = 0; k < states.size(); ++k) {
    float mean[2], spread[2];
    ensemble.aggregateAct(states[k].data(), mean, spread);
    EXPECT_EQ(commands[k].step, 10 + k);
    ASSERT_EQ(commands[k].action.size(), 2u);
    EXPECT_NEAR(commands[k].action[0], mean[0], 1e-6);
    EXPECT_NEAR(commands[k].action[1], mean[1], 1e-6);
    EXPECT_NEAR(spreads[k].std[0], spread[0], 1e-6);
    ASSERT_EQ(spreads[k].members.size(), 8u);
    float member[2];
    ensemble.act(2, states[k].data(), member);
    EXPECT_NEAR(spreads[k].members[4], member[0], 1e-6);
    EXPECT_GT(spread[0], 1e-4f);
  }
  node.interrupt();
  node.wait(10);
}

namespace {

// The node `name`'s track_angles, the reference client's (a list, so not on its command line).
void setDefaultTrackAngles(const std::string& name) {
  const auto angles = bamddpg::defaultScrTrackAngles();
  ros::param::set("/" + name + "/track_angles", std::vector<double>(angles.begin(), angles.end()));
}

// torcs_inference_node as `name` on /`ns`/car_state and car_command, with a 2-member checkpoint
// (storing `policy`), parameters of a new action every packet and the standard gearbox, and the
// drive-ending parameters `ending` (give_up_after, races, wait_for_recorder).
bamddpg_test::Child spawnDriver(const std::string& name, const std::string& ns, const std::vector<std::string>& ending,
                                const bamddpg::SettingsList& policy = {}) {
  const std::string path = "/tmp/bamddpg_" + name + ".ckpt";
  bamddpg::Ensemble ensemble(bamddpg_test::smallEnsemble(2, bamddpg::kTorcsStateSize, bamddpg::kTorcsActionSize, 8));
  bamddpg::saveActors(path, ensemble, policy);
  ros::param::set("/" + name + "/gear_upshift_kmh", std::vector<double>{50, 80, 110, 140, 170});
  setDefaultTrackAngles(name);
  std::vector<std::string> argv = {std::string(BAMDDPG_NODE_DIR) + "/torcs_inference_node",
                                   "__name:=" + name,
                                   "_checkpoint:=" + path,
                                   "_action_repeat:=1",
                                   "_brake_mapping:=positive_part",
                                   "_pedals:=both",
                                   "_observe_previous_action:=false",
                                   "_gear_downshift_margin_kmh:=0",
                                   "car_state:=/" + ns + "/car_state",
                                   "car_command:=/" + ns + "/car_command",
                                   "spread:=/" + ns + "/spread"};
  argv.insert(argv.end(), ending.begin(), ending.end());
  return bamddpg_test::spawn(argv, "/tmp/bamddpg_" + name + ".log");
}

}  // namespace

TEST(TorcsInference, AnswersEveryPacketActsEveryRepeatAndRefusesNonFiniteSensors) {
  bamddpg::Ensemble ensemble(
      bamddpg_test::smallEnsemble(3, bamddpg::kTorcsStateSize, bamddpg::kTorcsActionSize, 16, 5));
  for (int i = 0; i < ensemble.size(); ++i) ensemble.member(i).actor().params() *= 20.0f;  // commands well apart
  const std::string path = "/tmp/bamddpg_torcs_inference_test.ckpt";
  bamddpg::saveActors(path, ensemble);
  // A list cannot be given on a node's command line: the racing gearbox goes on the server first.
  ros::param::set("/torcs_inference/gear_upshift_kmh",
                  std::vector<double>(bamddpg::kCar1Trb1RpmUpshifts.begin(), bamddpg::kCar1Trb1RpmUpshifts.end()));
  setDefaultTrackAngles("torcs_inference");
  auto node = bamddpg_test::spawn(
      {std::string(BAMDDPG_NODE_DIR) + "/torcs_inference_node", "__name:=torcs_inference", "_checkpoint:=" + path,
       "_action_repeat:=2", "_brake_mapping:=positive_part", "_pedals:=both", "_observe_previous_action:=false",
       "_gear_downshift_margin_kmh:=7.5", "_give_up_after:=0", "_races:=0", "_wait_for_recorder:=false",
       "car_state:=/tinf/car_state", "car_command:=/tinf/car_command", "spread:=/tinf/spread"},
      "/tmp/bamddpg_torcs_inference_test.log");
  ros::NodeHandle nh;
  bamddpg_test::DiagnosticsWatch diagnostics(nh, "torcs_inference: Inference");
  bamddpg_test::MessageLog<bamddpg::CarCommand> log(nh, "/tinf/car_command", 20);
  auto state_pub = nh.advertise<bamddpg::CarState>("/tinf/car_state", 20);
  ASSERT_TRUE(waitUntil([&] { return state_pub.getNumSubscribers() > 0 && log.publishers() > 0; }, 20))
      << node.output();

  // Race 7, steps 0..4: sensors that change every packet; step 3's are broken.
  std::vector<bamddpg::CarState> states;
  for (uint32_t step = 0; step < 5; ++step) {
    bamddpg::CarState s;
    s.race = 7;
    s.step = step;
    s.speed_x = 5.0 + 4.0 * step;
    s.angle = 0.05 * step - 0.1;
    s.track_pos = 0.3 - 0.2 * step;
    for (size_t k = 0; k < s.track.size(); ++k) s.track[k] = 10.0 + k + step;
    if (step == 2) s.track[4] = std::nan("");  // due to act here: refused, the held action answers
    states.push_back(s);
  }
  for (size_t k = 0; k < states.size(); ++k) {
    state_pub.publish(states[k]);
    ASSERT_TRUE(waitUntil([&] { return log.size() > k; }, 5)) << "no answer to step " << k;
  }
  const auto expected = [&](const bamddpg::CarState& acted_on, const bamddpg::CarState& answering) {
    float observation[bamddpg::kTorcsStateSize], mean[bamddpg::kTorcsActionSize], spread[bamddpg::kTorcsActionSize];
    bamddpg::torcsObservation(bamddpg::nodes::fromMessage(acted_on), observation);
    ensemble.aggregateAct(observation, mean, spread);
    return bamddpg::nodes::toCommand(
        bamddpg::torcsCommand(mean, 0.0, {bamddpg::BrakeMapping::kPositivePart}, {bamddpg::kCar1Trb1RpmUpshifts, 7.5}),
        answering);
  };
  // Step 0 acts, 1 holds, 2 is refused (step 0's action held), 3 acts (the retry), 4 holds.
  const std::vector<size_t> acted_on = {0, 0, 0, 3, 3};
  const std::vector<bamddpg::CarCommand> commands = log.messages();
  ASSERT_EQ(commands.size(), states.size());
  for (size_t k = 0; k < states.size(); ++k) {
    const bamddpg::CarCommand want = expected(states[acted_on[k]], states[k]);
    EXPECT_EQ(commands[k].race, 7u);
    EXPECT_EQ(commands[k].step, k);
    EXPECT_NEAR(commands[k].steer, want.steer, 1e-6) << "step " << k;
    EXPECT_NEAR(commands[k].throttle, want.throttle, 1e-6) << "step " << k;
    EXPECT_NEAR(commands[k].brake, want.brake, 1e-6) << "step " << k;
    EXPECT_EQ(commands[k].upshift_kmh, want.upshift_kmh) << "the policy's gearbox, for the bridge";
    EXPECT_EQ(commands[k].downshift_margin_kmh, 7.5) << "and its hysteresis";
  }
  EXPECT_EQ(commands[0].upshift_kmh.size(), 5u);
  EXPECT_GT(std::abs(commands[3].steer - commands[0].steer), 1e-3) << "the members must act differently on new sensors";
  EXPECT_TRUE(waitUntil([&] { return diagnostics.value("packets refused") == "1"; }, 5));
  EXPECT_EQ(diagnostics.value("packets answered"), "4");
  node.interrupt();
  node.wait(10);
}

// A car that gets nowhere ends the drive: a race runs many times faster than real time, so a car
// stuck off the track would otherwise race (and be recorded) for hours of simulated time.
TEST(TorcsInference, GivesUpADriveThatGetsNowhereAndSaysWhere) {
  auto node = spawnDriver("torcs_give_up", "tgive", {"_give_up_after:=5", "_races:=1", "_wait_for_recorder:=false"});
  ros::NodeHandle nh;
  std::atomic<int> answers{0};
  auto command_sub = nh.subscribe<bamddpg::CarCommand>("/tgive/car_command", 50,
                                                       [&](const bamddpg::CarCommand::ConstPtr&) { ++answers; });
  auto state_pub = nh.advertise<bamddpg::CarState>("/tgive/car_state", 50);
  ASSERT_TRUE(waitUntil([&] { return state_pub.getNumSubscribers() > 0 && command_sub.getNumPublishers() > 0; }, 20))
      << node.output();
  // One packet per simulated second: 10 s on the grid (not counted), 5 s of 3 m each, then
  // creeping 0.25 m a second: the drive ends 5 s after the last 2 m, not before.
  bamddpg::CarState s;
  s.race = 2;
  s.dist_raced = 100.0;
  s.dist_from_start = 1220.0;
  s.track_pos = 1.4;
  int sent = 0;
  const auto send = [&](double lap_time, double moved) {
    s.step = static_cast<uint32_t>(sent++);
    s.header.stamp = ros::Time(50.0 + sent);
    s.cur_lap_time = lap_time;
    s.dist_raced += moved;
    s.dist_from_start += moved;
    state_pub.publish(s);
    return waitUntil([&] { return answers >= sent; }, 5);
  };
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(send(-10.0 + k, 0.0)) << "the grid is not counted";
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(send(k, 3.0)) << "moving " << k;
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(send(5 + k, 0.25)) << "creeping for " << k + 1 << " s";
  send(9, 0.25);  // 5 s since the last 2 m of progress
  EXPECT_EQ(node.wait(10), 1) << node.output();
  const std::string said = node.output();
  EXPECT_NE(said.find("giving up the drive"), std::string::npos) << said;
  EXPECT_NE(said.find("1236 m from the start line"), std::string::npos) << said;
}

// record:=true: a race runs many times faster than real time, so the driver takes the car's
// packets only once a recorder (a second subscriber to car_command) is there.
TEST(TorcsInference, WaitsForARecorderBeforeItDrives) {
  auto node = spawnDriver("torcs_recorded", "trec", {"_give_up_after:=0", "_races:=0", "_wait_for_recorder:=true"});
  ros::NodeHandle nh;
  std::atomic<int> commands{0};  // the bridge's subscription; what it receives is not checked
  auto bridge = nh.subscribe<bamddpg::CarCommand>("/trec/car_command", 5,
                                                  [&](const bamddpg::CarCommand::ConstPtr&) { ++commands; });
  auto state_pub = nh.advertise<bamddpg::CarState>("/trec/car_state", 5);
  ASSERT_TRUE(waitUntil([&] { return bridge.getNumPublishers() > 0; }, 20)) << node.output();
  EXPECT_FALSE(waitUntil([&] { return state_pub.getNumSubscribers() > 0; }, 1.5))
      << "the driver took packets before a recorder subscribed";
  // The recorder is another process (roscpp counts one subscriber per process and topic).
  auto recorder = bamddpg_test::spawn(
      {"rosbag", "record", "-O", "/tmp/bamddpg_torcs_recorder_test.bag", "__name:=trec_recorder", "/trec/car_command"},
      "/tmp/bamddpg_torcs_recorder_test_rosbag.log");
  EXPECT_TRUE(waitUntil([&] { return state_pub.getNumSubscribers() > 0; }, 15)) << node.output();
  recorder.interrupt();
  recorder.wait(10);
  node.interrupt();
  node.wait(10);
}

// A checkpoint that stores its policy drives with it: the parameters' gearbox, action repeat and
// track sensor angles give way to the file's, and the log names each one overridden. Its bridge
// keeps the default angles as a parameter but serves the same file (policy_checkpoint), so it asks
// for the file's angles, and the driver accepts it.
TEST(TorcsInference, ACheckpointStoringItsPolicyDrivesWithItOverTheParameters) {
  bamddpg::TorcsTaskConfig trained;
  trained.action_repeat = 2;
  trained.gearbox = {bamddpg::kCar1Trb1RpmUpshifts, 7.5};
  trained.track_angles = {-90, -60, -45, -30, -20, -15, -10, -5, -2, 0, 2, 5, 10, 15, 20, 30, 45, 60, 90};
  // The driver runs in the root namespace, so its bridge's parameters are /torcs_bridge/...
  setDefaultTrackAngles("torcs_bridge");
  ros::param::set("/torcs_bridge/policy_checkpoint", std::string("/tmp/bamddpg_torcs_stamped.ckpt"));
  struct BridgeParams {
    ~BridgeParams() { ros::param::del("/torcs_bridge"); }
  } other_tests_see_no_bridge;
  auto node = spawnDriver("torcs_stamped", "tstamp", {"_give_up_after:=0", "_races:=0", "_wait_for_recorder:=false"},
                          bamddpg::torcsPolicySettings(trained));
  ros::NodeHandle nh;
  bamddpg_test::MessageLog<bamddpg::CarCommand> log(nh, "/tstamp/car_command", 5);
  auto state_pub = nh.advertise<bamddpg::CarState>("/tstamp/car_state", 5);
  ASSERT_TRUE(waitUntil([&] { return state_pub.getNumSubscribers() > 0 && log.publishers() > 0; }, 20))
      << node.output();
  bamddpg::CarState s;
  s.race = 1;
  for (uint32_t step = 0; step < 3; ++step) {
    s.step = step;
    s.speed_x = 10.0 + 10.0 * step;  // new sensors every packet: an action every packet would change
    state_pub.publish(s);
    ASSERT_TRUE(waitUntil([&] { return log.size() > step; }, 5)) << "no answer to step " << step << "\n"
                                                                 << node.output();
  }
  const std::vector<bamddpg::CarCommand> commands = log.messages();
  EXPECT_EQ(commands[0].upshift_kmh,
            std::vector<double>(bamddpg::kCar1Trb1RpmUpshifts.begin(), bamddpg::kCar1Trb1RpmUpshifts.end()));
  EXPECT_EQ(commands[0].downshift_margin_kmh, 7.5);
  EXPECT_EQ(commands[1].steer, commands[0].steer) << "step 1 holds step 0's action (the file's action_repeat 2)";
  EXPECT_NE(commands[2].steer, commands[0].steer) << "step 2 acts on its own sensors";
  node.interrupt();
  node.wait(10);
  for (const char* said :
       {"drives with the policy it stores, where the configured one differs: ", "action_repeat: 2 (configured: 1)",
        "gear_upshift_kmh: [83, 131, 178, 227, 277]", "gear_downshift_margin_kmh: 7.5 (configured: 0)",
        "track_angles: [-90, -60, -45, -30, -20, -15, -10, -5, -2, 0, 2, 5, 10, 15, 20, 30, 45, 60, 90]"}) {
    EXPECT_NE(node.output().find(said), std::string::npos) << said << "\n" << node.output();
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_inference");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
