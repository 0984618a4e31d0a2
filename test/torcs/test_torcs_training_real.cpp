// Training over ROS (torcs_bridge_node + trainer_node) and in one process (TorcsEnvironment, as
// bamddpg_torcs_experiment does) from the same settings and seed: the episodes, their returns and
// the actors after them must be identical bit for bit. The car's state crosses the CarState
// message in the core's own units, so nothing is converted on the way. torcs_training_real_tracks.test
// runs it again on two tracks the episodes take in turn (the trainer asking its bridge for each
// race's track, the in-process race rotating them itself). The trainer's first lap check must then
// equal the same check driven here in one process with the same actors (on two tracks with
// keep_partial, so that it drives on past a failed track, over ROS as in one process).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <sstream>
#include <vector>

#include "../common/shipped_settings.h"
#include "../ros/test_helpers.h"
#include "bamddpg/CarCommand.h"
#include "bamddpg/EpisodeSummary.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/torcs_experiment.h"
#include "bamddpg/run/training_run.h"
#include "bamddpg/util/settings.h"

using bamddpg_test::waitUntil;

namespace {

constexpr int kEpisodes = 25;  // the trainer's check_every in the .test

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A lap check as TrainingRun writes it into lap_checks.csv, from passed to environments, less the
// wall time.
std::string checkFields(const bamddpg::Validation& v) {
  std::ostringstream out;
  out << std::setprecision(10) << (v.passed ? 1 : 0) << "," << v.steps << "," << v.total_reward << ","
      << v.members_passed << "," << v.members << "," << v.environments_passed << "," << v.environments;
  return out.str();
}

// The same fields of the first check in a run's lap_checks.csv ("" if there is none).
std::string firstCheckFields(const std::string& path) {
  std::istringstream in(readFile(path));
  std::string header, line;
  if (!std::getline(in, header) || !std::getline(in, line)) return "";
  std::vector<std::string> cells;
  std::istringstream row(line);
  for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
  if (cells.size() != 10) return "";
  return cells[2] + "," + cells[3] + "," + cells[4] + "," + cells[6] + "," + cells[7] + "," + cells[8] + "," + cells[9];
}

}  // namespace

TEST(TorcsTrainingReal, OverRosEqualsInProcess) {
  ros::NodeHandle nh, private_nh("~");
  // The .test's: the trainer's output_dir, the in-process race's port, the training tracks.
  const std::string ros_actors_file = private_nh.param<std::string>("ros_dir", "") + "/actors.ckpt";
  const std::string in_process_actors_file = private_nh.param<std::string>("ros_dir", "") + "_in_process.ckpt";
  const std::string ros_checks_file = private_nh.param<std::string>("ros_dir", "") + "/lap_checks.csv";
  const int port = private_nh.param("in_process_port", 0);
  const int lap_check_port = private_nh.param("lap_check_port", 0);
  const bool keep_partial = private_nh.param("keep_partial", false);  // the trainer's
  const std::string tracks = private_nh.param<std::string>("tracks", "road/aalborg");
  ASSERT_GT(port, 0) << "the .test sets in_process_port";
  ASSERT_GT(lap_check_port, 0) << "the .test sets lap_check_port";
  bamddpg_test::MessageLog<bamddpg::EpisodeSummary> episodes(nh, "/trainer/episode");
  // The .test's trainer waits for a recorder (wait_for_recorder): this test is one, on the episodes
  // and the car's commands, so no episode ends before the log above is subscribed.
  const boost::function<void(const bamddpg::CarCommand::ConstPtr&)> ignore = [](const bamddpg::CarCommand::ConstPtr&) {
  };
  const ros::Subscriber as_recorder = nh.subscribe<bamddpg::CarCommand>("/env0/car_command", 1, ignore);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::remove(ros_actors_file.c_str());  // a file left by an earlier run must not pass for this one's

  // The in-process run, meanwhile: the tool's settings, which config/train_torcs.yaml equals.
  bamddpg::TorcsExperimentConfig c = bamddpg::testing_support::shippedTorcsExperiment();
  c.environment.race.race_script = BAMDDPG_TORCS_RACE;
  c.environment.race.driver_dir = BAMDDPG_TORCS_DRIVER_DIR;
  bamddpg::setTrainingTracks(c.environment, bamddpg::settingItems(tracks));
  c.environment.race.port = port;
  c.environment.spare_port = port + 1;
  c.ensemble.seed = 2;
  c.train.seed = 2;
  c.train.episodes = kEpisodes;
  bamddpg::TorcsEnvironment torcs(c.environment);
  bamddpg::Ensemble ensemble(c.ensemble);
  bamddpg::CentralReplay replay(c.replay, bamddpg::kTorcsStateSize, bamddpg::kTorcsActionSize, c.ensemble.members,
                                bamddpg::replaySeed(c.ensemble.seed));
  std::vector<bamddpg::EpisodeRecord> in_process;
  bamddpg::trainBamddpg(ensemble, replay, {&torcs}, c.train,
                        [&](const bamddpg::EpisodeRecord& r) { in_process.push_back(r); });
  // As the trainer stores them: with the policy of its settings.
  bamddpg::saveActors(in_process_actors_file, ensemble, bamddpg::torcsPolicySettings(c.environment.task));
  ASSERT_EQ(static_cast<int>(in_process.size()), kEpisodes);
  long steps = 0;
  for (const auto& r : in_process) steps += r.steps;
  ASSERT_GT(steps, c.train.warmup_transitions + 500L) << "the members must have learnt for a while";

  // The trainer saves after its 25th episode (check_every) and goes on training.
  ASSERT_TRUE(waitUntil(
      [&] { return static_cast<int>(episodes.size()) >= kEpisodes + 1 && std::ifstream(ros_actors_file).good(); },
      240.0))
      << "the ROS trainer did not reach episode " << kEpisodes;
  {
    const std::vector<bamddpg::EpisodeSummary> over_ros = episodes.messages();
    for (int k = 0; k < kEpisodes; ++k) {
      const auto& ros_episode = over_ros[static_cast<size_t>(k)];
      const auto& local = in_process[static_cast<size_t>(k)];
      ASSERT_EQ(static_cast<int>(ros_episode.episode), local.episode) << "the log missed an episode";
      ASSERT_EQ(static_cast<int>(ros_episode.member), local.member) << "episode " << k;
      ASSERT_EQ(static_cast<int>(ros_episode.steps), local.steps) << "episode " << k;
      ASSERT_EQ(ros_episode.total_reward, local.total_reward) << "episode " << k;
    }
  }
  const std::string ros_actors = readFile(ros_actors_file);
  EXPECT_FALSE(ros_actors.empty());
  EXPECT_TRUE(ros_actors == readFile(in_process_actors_file)) << "the actors after " << kEpisodes << " episodes differ";

  // The trainer's lap check after those episodes (the first: nothing kept before it), in one
  // process as the tool drives it: a race of its own (of the training race's laps, as the .test's
  // bridge), the subpolicies judged (most_members).
  bamddpg::TorcsEnvironmentConfig check = bamddpg::lapCheckRace(c.environment, c.environment.race.track);
  check.race.port = lap_check_port;
  check.spare_port = 0;
  bamddpg::TorcsEnvironment lap(check);
  const bamddpg::Validation local_check = bamddpg::validateOnTracks(
      ensemble, lap, bamddpg::trainingTracks(c.environment), true, bamddpg::failuresAllowed(nullptr, keep_partial));
  const int tracks_count = static_cast<int>(bamddpg::trainingTracks(c.environment).size());
  EXPECT_EQ(local_check.environments, tracks_count);
  EXPECT_EQ(firstCheckFields(ros_checks_file), checkFields(local_check))
      << "the lap check over ROS (passed, steps, reward, subpolicies, tracks) differs from the one in process";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_torcs_training_real");
  return RUN_ALL_TESTS();
}
