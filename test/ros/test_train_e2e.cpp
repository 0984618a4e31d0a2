// End to end over ROS (train_e2e.test): trainer_node learns on arm_sim_node while rosbag records.
// The learning must show in the returns, and the bag must hold what was sent.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_srvs/Trigger.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>

#include "bamddpg/EpisodeSummary.h"
#include "bamddpg/learning/checkpoint.h"
#include "test_helpers.h"

namespace {
constexpr int kEpisodes = 120;
const std::string kBag = "/tmp/bamddpg_e2e_test.bag";
}  // namespace

TEST(TrainOverRos, ReturnsImproveAndTheBagHoldsTheRun) {
  std::remove(kBag.c_str());  // a bag of an earlier run must not be mistaken for this one
  auto recorder =
      bamddpg_test::spawn({"rosbag", "record", "-O", kBag, "/env0/observation", "/env0/command", "/env0/joint_states",
                           "/env0/transition", "/trainer/episode", "/tf", "__name:=e2e_recorder"},
                          "/tmp/bamddpg_e2e_recorder.log");
  // A failed ASSERT returns early: the recorder must not outlive the test (nor load the next ones).
  struct StopOnReturn {
    bamddpg_test::Child& child;
    ~StopOnReturn() {
      if (::waitpid(child.pid, nullptr, WNOHANG) == 0) {
        child.interrupt();
        child.wait(10.0);
      }
    }
  } stop_recorder{recorder};
  ros::NodeHandle nh;
  bamddpg_test::MessageLog<bamddpg::EpisodeSummary> episode_log(nh, "/trainer/episode");
  bamddpg_test::DiagnosticsWatch diagnostics(nh, "Training");  // the trainer's latest status
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(400.0);
  bool saved = false;
  for (;;) {
    const int done = static_cast<int>(episode_log.size());
    if (done >= kEpisodes) break;
    if (!saved && done >= kEpisodes / 2) {
      // The save service in the middle of training: a whole ensemble, served between two steps.
      std_srvs::Trigger save;
      ASSERT_TRUE(ros::service::call("/trainer/save", save));
      EXPECT_TRUE(save.response.success) << save.response.message;
      const bamddpg::CheckpointInfo info = bamddpg::inspectCheckpoint(save.response.message);
      EXPECT_EQ(info.members, 3);
      saved = true;
    }
    ASSERT_LT(ros::WallTime::now(), deadline) << "training over ROS did not finish in time";
    ros::WallDuration(0.1).sleep();
  }
  ros::WallDuration(1.0).sleep();
  recorder.interrupt();
  ASSERT_EQ(recorder.wait(30.0), 0) << recorder.output();

  const std::vector<bamddpg::EpisodeSummary> episodes = episode_log.messages();
  ASSERT_GE(episodes.size(), static_cast<size_t>(kEpisodes));
  long steps = 0;
  for (int e = 0; e < kEpisodes; ++e) {
    EXPECT_EQ(episodes[static_cast<size_t>(e)].episode, static_cast<uint32_t>(e));
    EXPECT_EQ(episodes[static_cast<size_t>(e)].member, static_cast<uint32_t>(e % 3)) << "members take turns";
    steps += episodes[static_cast<size_t>(e)].steps;
  }
  // The learning metrics ride along: no update in the warm-up, then a growing count and a loss.
  const bamddpg::EpisodeSummary& last_episode = episodes[static_cast<size_t>(kEpisodes - 1)];
  EXPECT_EQ(episodes.front().updates, 0u);
  EXPECT_GT(last_episode.updates, episodes[static_cast<size_t>(kEpisodes / 2)].updates);
  EXPECT_GT(last_episode.critic_loss, 0.0);
  EXPECT_GT(last_episode.replay_size, 0u);
  EXPECT_LT(last_episode.noise_scale, 1.0);
  auto meanReturn = [&](int from, int to) {
    double sum = 0;
    for (int e = from; e < to; ++e) sum += episodes[static_cast<size_t>(e)].total_reward;
    return sum / (to - from);
  };
  const double first = meanReturn(0, 20), last = meanReturn(kEpisodes - 20, kEpisodes);
  // Seed 1 here: first 20 average -92.8, episodes 100-119 average 78.9 (the same run in-process).
  EXPECT_GT(last, first + 80.0) << "first 20 episodes " << first << ", last 20 " << last;

  // `rosbag record` hands the file over to its recorder process, which renames it from
  // .bag.active once closed, a moment after the wrapper exits.
  rosbag::Bag bag;
  const ros::WallTime bag_deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  for (bool opened = false; !opened;) {
    try {
      bag.open(kBag, rosbag::bagmode::Read);
      opened = true;
    } catch (const rosbag::BagException&) {
      ASSERT_LT(ros::WallTime::now(), bag_deadline) << kBag << " was not closed";
      ros::WallDuration(0.2).sleep();
    }
  }
  std::map<std::string, long> counts;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) ++counts[m.getTopic()];
  EXPECT_EQ(counts["/trainer/episode"], kEpisodes);
  // rosbag record's subscriber queues (100 messages each) overflow when the recorder is starved of
  // CPU, so the high-rate topics may lose some messages: 0.3 % with the machine otherwise idle,
  // up to 5.1 % with two TORCS trainings and a fuzzer beside it; more than 15 % lost (recording
  // broken), or more messages than sent, is a failure.
  auto expectMostOf = [&](const std::string& topic, long sent) {
    EXPECT_LE(counts[topic], sent) << topic;
    EXPECT_GE(counts[topic], sent * 85 / 100) << topic;
  };
  expectMostOf("/env0/command", steps);
  expectMostOf("/env0/transition", steps);
  // One observation and one joint state per step and per reset (the observation is latched, so
  // the recorder also gets the one of the episode the simulator started with).
  expectMostOf("/env0/observation", steps + kEpisodes + 1);
  expectMostOf("/env0/joint_states", steps + kEpisodes);
  expectMostOf("/tf", steps + kEpisodes);
  // The trainer's diagnostics: its episodes, replay and update rate, once a second.
  const char* const kNonFinite = "states not finite (episodes cut, races replaced)";
  for (const char* key : {"episodes", "episodes per second", "member updates per second", "replay size",
                          "seconds since the last checkpoint", kNonFinite}) {
    EXPECT_NE(diagnostics.value(key), "") << "no '" << key << "' in the trainer's diagnostics";
  }
  if (!diagnostics.value("replay size").empty()) {
    EXPECT_GT(std::stol(diagnostics.value("replay size")), 1000);
  }
  if (!diagnostics.value(kNonFinite).empty()) {
    EXPECT_EQ(diagnostics.value(kNonFinite), "0") << "the arm sends only finite states";
  }
  // The run directory holds the parameters the trainer ran with, under the YAML's keys.
  std::ifstream settings("/tmp/bamddpg_e2e_test/settings.yaml");
  const std::string text((std::istreambuf_iterator<char>(settings)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\nepisodes: " + std::to_string(kEpisodes) + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nactor_hidden: [128, 128]\n"), std::string::npos) << text;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_train_e2e");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
