// Every node refuses a wrong configuration with a FATAL message naming it and exit code 1
// (node_params.test loads the shipped YAML files under each test's node name first), and the
// shipped training YAML equals the in-process tool's defaults.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "../../src/nodes/torcs_trainer_setup.h"
#include "../common/shipped_settings.h"
#include "../common/small_ensemble.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/run_settings.h"
#include "test_helpers.h"

using bamddpg_test::spawn;

namespace {

const std::string kBin = BAMDDPG_NODE_DIR;

// Starts `node` under a fresh name whose private parameters are a copy of /templates/<config>
// plus `extra` (a private parameter given on the command line stays on the server, so every case
// needs its own name); expects exit code 1 and a FATAL message containing `message`.
void expectRejected(const std::string& node, const std::string& config, const std::vector<std::string>& extra,
                    const std::string& message, const std::string& ns = "",
                    const std::function<void(XmlRpc::XmlRpcValue&)>& edit = {}) {
  static int counter = 0;
  const std::string name = "case" + std::to_string(++counter);
  XmlRpc::XmlRpcValue params;
  ASSERT_TRUE(ros::param::get("/templates/" + config, params));
  if (edit) edit(params);  // for values the command line cannot carry (lists)
  ros::param::set(ns + "/" + name, params);
  std::vector<std::string> argv = {kBin + "/" + node, "__name:=" + name};
  if (!ns.empty()) argv.push_back("__ns:=" + ns);
  argv.insert(argv.end(), extra.begin(), extra.end());
  auto child = spawn(argv, "/tmp/bamddpg_param_test_" + name + ".log");
  const int code = child.wait(30.0);
  const std::string out = child.output();
  EXPECT_EQ(code, 1) << node << " " << name << " should exit with 1; output:\n" << out;
  EXPECT_NE(out.find("FATAL"), std::string::npos) << out;
  EXPECT_NE(out.find(message), std::string::npos) << "expected '" << message << "' in:\n" << out;
}

// A small checkpoint for a task with these sizes, to offer a node made for another task.
std::string tinyCheckpoint(const std::string& name, int state_size, int action_size) {
  const std::string path = "/tmp/bamddpg_param_test_" + name + ".ckpt";
  bamddpg::saveCheckpoint(path, bamddpg::Ensemble(bamddpg_test::smallEnsemble(2, state_size, action_size, 8)));
  return path;
}

}  // namespace

TEST(ArmSimParams, RejectsWrongValuesAndAMissingOrBrokenUrdf) {
  expectRejected("arm_sim_node", "arm_sim", {"_dt:=-0.1"}, "/dt must be > 0");
  expectRejected("arm_sim_node", "arm_sim", {"_max_steps:=0"}, "/max_steps must be a positive integer");
  expectRejected("arm_sim_node", "arm_sim", {"_real_time:=maybe"}, "/real_time has the wrong type");
  expectRejected("arm_sim_node", "arm_sim", {}, "robot_description (the arm's URDF) is missing", "/no_urdf");
  expectRejected("arm_sim_node", "arm_sim", {}, "arm URDF: urdfdom could not parse", "/broken_urdf");
  expectRejected("arm_sim_node", "arm_sim", {}, "must be revolute or continuous", "/prismatic_urdf");
}

TEST(TrainerParams, RejectsWrongValues) {
  expectRejected("trainer_node", "trainer", {"_members:=0"}, "/members must be a positive integer");
  expectRejected("trainer_node", "trainer", {"_replay_capacity:=0"}, "replay_capacity must be a positive integer");
  expectRejected("trainer_node", "trainer", {"_replay_capacity:=10"},
                 "replay_capacity (10) must be at least batch_size");
  expectRejected("trainer_node", "trainer", {"_subsample_ratio:=1.5"}, "subsample_ratio must be in (0, 1]");
  expectRejected("trainer_node", "trainer", {"_tau:=0.0"}, "tau must be in (0, 1]");
  expectRejected("trainer_node", "trainer", {"_updates_per_step:=0"}, "/updates_per_step must be a positive integer");
  expectRejected("trainer_node", "trainer", {"_actor_preactivation_penalty:=-1.0"},
                 "actor_preactivation_penalty must be >= 0");
  expectRejected("trainer_node", "trainer", {"_envs:=2"}, "envs (2) must be 1 (the members take turns) or members (3)");
  expectRejected("trainer_node", "trainer", {}, "actor_hidden must be a non-empty list", "",
                 [](XmlRpc::XmlRpcValue& p) { p["actor_hidden"][1] = 0; });
  expectRejected("trainer_node", "trainer", {}, "critic_hidden has the wrong type", "",
                 [](XmlRpc::XmlRpcValue& p) { p["critic_hidden"] = "wide"; });
  expectRejected("trainer_node", "trainer", {"_gamma:=1.5"}, "gamma must be in");
  expectRejected("trainer_node", "trainer", {"_keep_rule:=best"}, "keep_rule must be fastest, latest or most_members");
  expectRejected("trainer_node", "trainer", {"_check_episodes:=0"}, "/check_episodes must be a positive integer");
  expectRejected("trainer_node", "trainer", {"_minutes:=-1.0"}, "/minutes must be >= 0");
  expectRejected("trainer_node", "trainer", {"_step_budget:=-5"}, "/step_budget must be an integer >= 0");
  expectRejected("trainer_node", "trainer", {"_resume:=true", "_force:=true"}, "resume and force exclude each other");
}

// A resume given other settings than the run's settings.yaml would learn something else under a
// file that no longer describes it: refused with the key and both values, unless accepted.
TEST(TrainerParams, AResumeWithOtherSettingsIsRefusedUnlessAccepted) {
  const std::string dir = "/tmp/bamddpg_param_test_changed_run";
  std::system(
      ("rm -rf " + dir + " && mkdir -p " + dir + " && printf '# a run\\ngamma: 0.5\\n' > " + dir + "/settings.yaml")
          .c_str());
  expectRejected("trainer_node", "trainer", {"_output_dir:=" + dir, "_resume:=true"}, "gamma: 0.5 -> 0.95");
  // Accepted, the resume goes on to the checkpoint (none here).
  expectRejected("trainer_node", "trainer", {"_output_dir:=" + dir, "_resume:=true", "_accept_changed_settings:=true"},
                 "run.ckpt: cannot open the file");
}

TEST(TrainerParams, NeverOverwritesAnEarlierRunAndResumesOnlyFromACheckpoint) {
  // A directory holding a run's learning curve: refused without resume or force.
  const std::string held = "/tmp/bamddpg_param_test_held_run";
  std::system(
      ("rm -rf " + held + " && mkdir -p " + held + " && echo episode > " + held + "/learning_curve.csv").c_str());
  expectRejected("trainer_node", "trainer", {"_output_dir:=" + held}, "holds a run already");
  // resume without a checkpoint there: refused, the parameters to look at named.
  expectRejected("trainer_node", "trainer", {"_output_dir:=" + held, "_resume:=true"},
                 "run.ckpt: cannot open the file (missing or unreadable) (parameters output_dir, resume, force)");
  std::ifstream curve(held + "/learning_curve.csv");
  std::string first;
  std::getline(curve, first);
  EXPECT_EQ(first, "episode") << "a refused start must leave the earlier run's files alone";
}

// `roslaunch --ros-args` lists every launch file's arguments with what they do.
TEST(LaunchFiles, EveryArgumentHasADocAndRoslaunchListsThem) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(BAMDDPG_LAUNCH_DIR)) {
    if (entry.path().extension() != ".launch") continue;
    ++files;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // Declarations (<arg name=... [default=...]/>); an <arg ... value=...> passes a value on.
    for (size_t at = text.find("<arg "); at != std::string::npos; at = text.find("<arg ", at + 1)) {
      const std::string tag = text.substr(at, text.find('>', at) - at);
      if (tag.find(" value=") != std::string::npos) continue;
      EXPECT_NE(tag.find(" doc=\""), std::string::npos) << entry.path().filename() << ": " << tag;
    }
    const std::string command = "roslaunch --ros-args " + entry.path().string() + " > /dev/null 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
  }
  EXPECT_GE(files, 10);
}

TEST(InferenceParams, RejectsMissingDamagedOrMismatchedCheckpoints) {
  expectRejected("inference_node", "inference", {"_checkpoint:=/nonexistent.ckpt"}, "cannot open the file");
  const std::string broken = "/tmp/bamddpg_param_test_broken.ckpt";
  std::FILE* f = std::fopen(broken.c_str(), "wb");
  std::fputs("BAMDDPG\nthis is no checkpoint", f);
  std::fclose(f);
  expectRejected("inference_node", "inference", {"_checkpoint:=" + broken}, "checksum mismatch");

  const std::string other = tinyCheckpoint("car", 29, 3);
  expectRejected("inference_node", "inference", {"_checkpoint:=" + other}, "trained for state 29 / action 3");
}

TEST(TorcsBridgeParams, RejectsWrongValuesAndAMissingRaceScript) {
  expectRejected("torcs_bridge_node", "torcs_bridge", {"_port:=70000"}, "/port must be a UDP port");
  expectRejected("torcs_bridge_node", "torcs_bridge", {"_server_address:=localhost"}, "numeric IPv4");
  expectRejected("torcs_bridge_node", "torcs_bridge", {"_answer_window:=0.0"}, "/answer_window must be > 0");
  expectRejected("torcs_bridge_node", "torcs_bridge", {}, "track_angles must be a list of 19 angles", "",
                 [](XmlRpc::XmlRpcValue& p) {
                   XmlRpc::XmlRpcValue shorter;
                   shorter.setSize(18);
                   for (int i = 0; i < 18; ++i) shorter[i] = p["track_angles"][i];
                   p["track_angles"] = shorter;
                 });
  expectRejected("torcs_bridge_node", "torcs_bridge", {"_launch_races:=true", "_race_script:=/nonexistent.sh"},
                 "race_script '/nonexistent.sh' does not exist");
  expectRejected("torcs_bridge_node", "torcs_bridge", {"_launch_races:=true", "_spare_port:=3199"},
                 "/spare_port must be 0 or a UDP port other than port");
  expectRejected("torcs_bridge_node", "torcs_bridge", {"_launch_races:=true", "_spare_port:=-1"},
                 "/spare_port must be an integer >= 0");
  expectRejected("torcs_bridge_node", "torcs_bridge", {"_policy_checkpoint:=/nonexistent.ckpt"},
                 "/policy_checkpoint: checkpoint /nonexistent.ckpt: cannot open the file");
}

TEST(TorcsInferenceParams, RejectsABadRepeatAGearboxOfTheWrongTypeANegativeGiveUpAndAnArmCheckpoint) {
  const std::string path = tinyCheckpoint("arm", 7, 2);
  expectRejected("torcs_inference_node", "torcs_inference", {"_checkpoint:=" + path, "_action_repeat:=0"},
                 "/action_repeat must be a positive integer");
  expectRejected("torcs_inference_node", "torcs_inference", {"_checkpoint:=" + path, "_gear_upshift_kmh:=fast"},
                 "/gear_upshift_kmh has the wrong type");
  expectRejected("torcs_inference_node", "torcs_inference", {"_checkpoint:=" + path, "_give_up_after:=-1.0"},
                 "/give_up_after must be >= 0");
  expectRejected(
      "torcs_inference_node", "torcs_inference", {"_checkpoint:=" + path},
      "trained for state 7 / action 2, but the TORCS task with the configured policy has state 29 / action 3");
  const std::string torcs = tinyCheckpoint("torcs", bamddpg::kTorcsStateSize, bamddpg::kTorcsActionSize);
  expectRejected(
      "torcs_inference_node", "torcs_inference", {"_checkpoint:=" + torcs, "_observe_previous_action:=true"},
      "trained for state 29 / action 3, but the TORCS task with the configured policy has state 32 / action 3 "
      "(observe_previous_action true)");
  expectRejected(
      "torcs_inference_node", "torcs_inference", {"_checkpoint:=" + torcs},
      "/other_angles/torcs_bridge/track_angles is [-90, -60, -45, -30, -20, -15, -10, -5, -2, 0, 2, 5, 10, 15, "
      "20, 30, 45, 60, 90], but the policy observes the track sensors along [-90, -75, -60",
      "/other_angles");
  // A bridge that keeps the default angles as a parameter but serves a file storing others.
  bamddpg::TorcsTaskConfig other;
  other.track_angles = {-90, -60, -45, -30, -20, -15, -10, -5, -2, 0, 2, 5, 10, 15, 20, 30, 45, 60, 90};
  const std::string stored = "/tmp/bamddpg_param_test_stored_angles.ckpt";
  bamddpg::saveActors(
      stored, bamddpg::Ensemble(bamddpg_test::smallEnsemble(2, bamddpg::kTorcsStateSize, bamddpg::kTorcsActionSize, 8)),
      bamddpg::torcsPolicySettings(other));
  ros::param::set("/stored_angles/torcs_bridge/policy_checkpoint", stored);
  expectRejected("torcs_inference_node", "torcs_inference", {"_checkpoint:=" + torcs},
                 "the bridge asks for the angles of " + stored +
                     ", [-90, -60, -45, -30, -20, -15, -10, -5, -2, 0, 2, 5, "
                     "10, 15, 20, 30, 45, 60, 90], but the policy observes the track sensors along [-90, -75, -60",
                 "/stored_angles");
}

TEST(TorcsTrainerParams, RejectsWrongValues) {
  expectRejected("trainer_node", "torcs_trainer", {"_task:=boat"}, "/task must be arm or torcs");
  expectRejected("trainer_node", "torcs_trainer", {"_noise_brake_mu:=2.0"}, "noise_brake_mu must be in");
  expectRejected("trainer_node", "torcs_trainer", {"_reward_scale:=0.0"}, "/reward_scale must be > 0");
  expectRejected("trainer_node", "torcs_trainer", {"_publish_transitions:=true"}, "not available for TORCS");
  expectRejected("trainer_node", "torcs_trainer", {"_max_steps:=0"}, "/max_steps must be a positive integer");
  expectRejected("trainer_node", "torcs_trainer", {"_brake_keep_probability:=1.5"},
                 "brake_keep_probability must be in");
  expectRejected("trainer_node", "torcs_trainer", {"_brake_mapping:=linear"}, "must be affine or positive_part");
  expectRejected("trainer_node", "torcs_trainer", {"_pedals:=left_foot"}, "must be both or one_foot");
  expectRejected("trainer_node", "torcs_trainer", {"_brake_pulse_steps:=0"},
                 "brake_pulse_steps must be a positive integer");
  expectRejected("trainer_node", "torcs_trainer", {"_n_step:=0"}, "n_step must be a positive integer");
  expectRejected("trainer_node", "torcs_trainer", {"_policy_delay:=0"}, "policy_delay must be a positive integer");
  expectRejected("trainer_node", "torcs_trainer", {"_policy_average_rate:=1.5"},
                 "policy_average_rate must be in [0, 1]");
  expectRejected("trainer_node", "torcs_trainer", {"_target_noise:=-0.2"}, "target_noise must be >= 0");
  expectRejected("trainer_node", "torcs_trainer", {}, "track_angles must be 19 angles ascending in [-90, 90] degrees",
                 "", [](XmlRpc::XmlRpcValue& p) { p["track_angles"][9] = 1.0; });
  expectRejected("trainer_node", "torcs_trainer", {}, "/other_angles/env0/torcs_bridge/track_angles is [-90, -60",
                 "/other_angles");
}

namespace {
// A config as its settings, less the track (a launch argument, not a key): equal lists, equal configs.
bamddpg::SettingsList settingsOf(bamddpg::SettingsList s) {
  s.erase(std::remove_if(s.begin(), s.end(), [](const auto& kv) { return kv.first == "track"; }), s.end());
  return s;
}
}  // namespace

// The YAML as roslaunch loads it, read by the nodes' reader, is what the tools run by default.
TEST(TrainTorcsYaml, EqualsTheInProcessDefaults) {
  const bamddpg::nodes::ParamReader params(ros::NodeHandle("/torcs_trainer_defaults"));
  EXPECT_EQ(settingsOf(bamddpg::torcsSettings(bamddpg::readTorcsExperiment(params))),
            settingsOf(bamddpg::torcsSettings(bamddpg::testing_support::shippedTorcsExperiment())));
}

TEST(TrainArmYaml, EqualsTheInProcessDefaults) {
  const bamddpg::nodes::ParamReader params(ros::NodeHandle("/trainer_defaults"));
  EXPECT_EQ(bamddpg::armSettings(bamddpg::readArmExperiment(params)),
            bamddpg::armSettings(bamddpg::testing_support::shippedArmExperiment()));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_node_params");
  return RUN_ALL_TESTS();
}
