// An actors file of a TORCS run stores how its policy acts; a driver given other settings drives
// with the file's and is told which it overrode; an older file drives with the settings given.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "../common/child_process.h"
#include "../common/shipped_settings.h"
#include "bamddpg/run/checkpoint_policy.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/training_session.h"

using namespace bamddpg;

namespace {

// A small ensemble of the task's shape: the policy, not the networks, is under test.
Ensemble actorsFor(const TorcsTaskConfig& task) {
  EnsembleConfig c;
  c.members = 2;
  c.threads = 1;
  c.member.state_size = task.stateSize();
  c.member.action_size = kTorcsActionSize;
  c.member.actor_hidden = {8};
  c.member.critic_hidden = {8};
  return Ensemble(c);
}

class CheckpointPolicy : public ::testing::Test {
 protected:
  void TearDown() override { std::remove(path_.c_str()); }
  std::string path_ = ::testing::TempDir() + "bamddpg_policy_" + std::to_string(::getpid()) + ".ckpt";
  TorcsTaskConfig defaults_ = testing_support::shippedTorcsExperiment().environment.task;
  TorcsTaskConfig road_ = testing_support::shippedTorcsExperiment("racing_road_pulses.yaml").environment.task;
};

}  // namespace

TEST_F(CheckpointPolicy, AFileDrivesWithThePolicyItStoresAndNamesWhatItOverrides) {
  saveActors(path_, actorsFor(road_), torcsPolicySettings(road_));
  const DrivingPolicy p = drivingPolicy(path_, inspectCheckpoint(path_), defaults_);
  EXPECT_TRUE(p.stored);
  EXPECT_EQ(p.task.gearbox.upshifts, kCar1Trb1RpmUpshifts);
  EXPECT_EQ(p.task.gearbox.downshift_margin, 10.0);
  EXPECT_EQ(torcsPolicySettings(p.task), torcsPolicySettings(road_));
  // The rest of the task is the configured one's: the file holds how to act, not what to learn.
  EXPECT_EQ(p.task.reward.kind, defaults_.reward.kind);
  EXPECT_EQ(p.task.episode.max_steps, defaults_.episode.max_steps);
  ASSERT_EQ(p.overridden.size(), 2u);
  EXPECT_EQ(p.overridden[0], "gear_upshift_kmh: [83, 131, 178, 227, 277] (configured: [50, 80, 110, 140, 170])");
  EXPECT_EQ(p.overridden[1], "gear_downshift_margin_kmh: 10 (configured: 0)");
  EXPECT_EQ(describeDrivingPolicy("F", p), "F drives with the policy it stores, where the configured one differs: " +
                                               p.overridden[0] + "; " + p.overridden[1]);
  const DrivingPolicy same = drivingPolicy(path_, inspectCheckpoint(path_), road_);
  EXPECT_TRUE(same.overridden.empty());
  EXPECT_EQ(describeDrivingPolicy("F", same), "F drives with the policy it stores (the configured one)");
}

TEST_F(CheckpointPolicy, AFileStoringNoneDrivesWithTheConfiguredPolicy) {
  saveActors(path_, actorsFor(road_));
  const DrivingPolicy p = drivingPolicy(path_, inspectCheckpoint(path_), road_);
  EXPECT_FALSE(p.stored);
  EXPECT_TRUE(p.overridden.empty());
  EXPECT_NE(describeDrivingPolicy("F", p).find("F stores no policy"), std::string::npos);
  EXPECT_EQ(torcsPolicySettings(p.task), torcsPolicySettings(road_));
  // Its actors must still take the observation the configured policy makes.
  TorcsTaskConfig observing = road_;
  observing.observe_previous_action = true;
  try {
    drivingPolicy(path_, inspectCheckpoint(path_), observing);
    ADD_FAILURE() << "actors of 29 inputs were given 32";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("observe_previous_action"), std::string::npos) << e.what();
  }
}

TEST_F(CheckpointPolicy, AStoredPolicyThatDoesNotReadOrFitIsRefusedNamingTheFile) {
  SettingsList bad = torcsPolicySettings(road_);
  bad[0].second = "0";  // action_repeat
  saveActors(path_, actorsFor(road_), bad);
  try {
    drivingPolicy(path_, inspectCheckpoint(path_), defaults_);
    ADD_FAILURE() << "an action repeat of 0 was driven";
  } catch (const SettingsError& e) {
    EXPECT_NE(std::string(e.what()).find("action_repeat (from checkpoint " + path_), std::string::npos) << e.what();
  }
  TorcsTaskConfig observing = road_;
  observing.observe_previous_action = true;
  saveActors(path_, actorsFor(road_), torcsPolicySettings(observing));  // 29 inputs, a policy of 32
  EXPECT_THROW(drivingPolicy(path_, inspectCheckpoint(path_), road_), CheckpointError);
}

// bamddpg_merge_actors --policy: how an older file is given the policy of a settings file.
TEST_F(CheckpointPolicy, TheMergeToolStoresTheSettingsFilesPolicyAndRefusesAnother) {
  saveActors(path_, actorsFor(road_));
  const std::string out = path_ + ".stamped", log = path_ + ".log";
  const std::string road_yaml = tools::configDirectory() + "/racing_road_pulses.yaml";
  auto tool = bamddpg_test::spawn({BAMDDPG_MERGE_TOOL, "--policy", road_yaml, out, path_}, log);
  ASSERT_EQ(tool.wait(30), 0) << tool.output();
  EXPECT_EQ(inspectCheckpoint(out).policy, torcsPolicySettings(road_));
  // Stamped again with another configuration's policy: refused, naming the key, nothing written.
  const std::string again = path_ + ".again";
  tool =
      bamddpg_test::spawn({BAMDDPG_MERGE_TOOL, "--policy", tools::configDirectory() + "/racing.yaml", again, out}, log);
  EXPECT_EQ(tool.wait(30), 1);
  EXPECT_NE(tool.output().find("stores a policy other than the policy given (gear_downshift_margin_kmh: 10, not 0)"),
            std::string::npos)
      << tool.output();
  EXPECT_FALSE(std::ifstream(again).good());
  tool = bamddpg_test::spawn({BAMDDPG_MERGE_TOOL, "--policy", road_yaml + ".missing", again, path_}, log);
  EXPECT_EQ(tool.wait(30), 1);
  EXPECT_NE(tool.output().find(".missing"), std::string::npos) << tool.output();
  tool = bamddpg_test::spawn({BAMDDPG_MERGE_TOOL, out, path_}, log);  // one input, no --policy: nothing to do
  EXPECT_EQ(tool.wait(30), 2);
  for (const std::string& p : {out, log}) std::remove(p.c_str());
}

// --replace: the same networks stored with another policy (another gearbox), each change printed.
TEST_F(CheckpointPolicy, TheMergeToolReplacesAStoredPolicyWhenAskedAndSaysWhatChanged) {
  saveActors(path_, actorsFor(road_), torcsPolicySettings(road_));
  const std::string out = path_ + ".replaced", log = path_ + ".log";
  auto tool = bamddpg_test::spawn(
      {BAMDDPG_MERGE_TOOL, "--policy", tools::configDirectory() + "/racing.yaml", "--replace", out, path_}, log);
  ASSERT_EQ(tool.wait(30), 0) << tool.output();
  EXPECT_NE(tool.output().find("gear_downshift_margin_kmh: 0 (stored: 10)"), std::string::npos) << tool.output();
  TorcsTaskConfig racing = road_;
  racing.gearbox.downshift_margin = 0.0;
  EXPECT_EQ(inspectCheckpoint(out).policy, torcsPolicySettings(racing));
  Ensemble original = actorsFor(road_), replaced = actorsFor(road_);
  loadCheckpoint(path_, original);
  loadCheckpoint(out, replaced);
  EXPECT_EQ(replaced.member(0).actor().params(), original.member(0).actor().params());
  for (const std::string& p : {out, log}) std::remove(p.c_str());
}

TEST_F(CheckpointPolicy, ATorcsRunsActorsStoreEveryPolicyKeyOfItsSettings) {
  const TorcsExperimentConfig c = testing_support::shippedTorcsExperiment("racing_road_pulses.yaml");
  const SettingsList policy = torcsLearner(c).actors_policy;
  EXPECT_EQ(policy, torcsPolicySettings(c.environment.task));
  const SettingsList all = torcsSettings(c);
  for (const auto& entry : policy) {
    EXPECT_NE(std::find(all.begin(), all.end(), entry), all.end()) << entry.first << " is not the run's";
  }
  // Exactly readTorcsPolicy's keys: each one read back, none of the others needed.
  const auto text = std::make_shared<TextSettings>(textSettings(policy, "a test"));
  EXPECT_EQ(torcsPolicySettings(readTorcsPolicy(SettingsReader(text))), policy);
  EXPECT_TRUE(text->unread().empty());
}
