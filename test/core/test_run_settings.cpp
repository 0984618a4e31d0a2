// Settings both ways: the shipped config/*.yaml read by the core's readers is the in-process
// default, a run's settings.yaml reads back to the config that wrote it (every key, changed one at
// a time), and the tools' flags and files are refused with the key named when they are wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include <unistd.h>

#include "../../src/tools/yaml_settings.h"
#include "../common/shipped_settings.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/torcs_experiment.h"
#include "bamddpg/run/training_session.h"

using namespace bamddpg;

namespace {

const std::string kConfig = BAMDDPG_CONFIG_DIR;

std::shared_ptr<TextSettings> yamlFiles(const std::vector<std::string>& files) {
  auto settings = std::make_shared<TextSettings>();
  for (const std::string& f : files) tools::loadYamlFile(kConfig + "/" + f, *settings);
  return settings;
}

// The keys a reader does not take: what the list says it was written for, the race's track.
bool readerSkips(const std::string& key) { return key == "task" || key == "track"; }

// Another valid value of the same type: what a reader that ignored or swapped the key would miss.
std::string changed(const std::string& key, const std::string& value) {
  if (value == "true") return "false";
  if (value == "false") return "true";
  if (value == "positive_part") return "affine";
  if (value == "affine") return "positive_part";
  if (value == "eq14") return "progress";
  if (value == "progress") return "eq14";
  if (value == "both") return "one_foot";
  if (value == "one_foot") return "both";
  if (key == "keep_rule") return value == "latest" ? "fastest" : "latest";
  if (key == "envs") return value == "1" ? "3" : "1";  // 1 or members (3)
  if (key == "gear_upshift_kmh") return "[83, 131, 178, 227, 277]";
  if (key == "track_angles") return "[-90, -60, -40, -25, -15, -10, -6, -3, -1, 0, 1, 3, 6, 10, 15, 25, 40, 60, 90]";
  if (value.front() == '[') return "[48, 24, 12]";
  const bool fraction = key.find("_mu") != std::string::npos || key.find("probability") != std::string::npos;
  if (value.find_first_of(".e") == std::string::npos && !fraction) {
    return std::to_string(std::stoi(value) + 1);
  }
  const double v = std::stod(value);
  return settingText(v == 0.0 ? 0.25 : v * 0.5);
}

template <typename Config>
void expectEveryKeyReadsBack(const SettingsList& written, Config (*read)(const SettingsReader&),
                             SettingsList (*write)(const Config&)) {
  int checked = 0;
  for (const auto& [key, value] : written) {
    if (readerSkips(key)) continue;
    auto text = std::make_shared<TextSettings>(textSettings(written, "a test"));
    const std::string other = changed(key, value);
    ASSERT_NE(other, value) << key;
    text->set(key, other, "a test");
    const SettingsList back = write(read(SettingsReader(text)));
    const auto found = std::find_if(back.begin(), back.end(), [&](const auto& kv) { return kv.first == key; });
    ASSERT_NE(found, back.end()) << key;
    EXPECT_EQ(found->second, other) << key << " was not read back";
    ++checked;
  }
  EXPECT_GE(checked, 25);
}

}  // namespace

// What trainer_node alone reads of config/train_*.yaml; the run specification reads all the rest.
const std::vector<std::string> kTorcsNodeKeys{
    "accept_changed_settings", "bridges_in_trainer", "force", "publish_transitions", "resume", "step_timeout", "task",
    "wait_for_recorder"};

TEST(RunSettings, TheRunSpecificationReadsEveryKeyOfTheShippedTorcsYamlButTheNodes) {
  const auto yaml = yamlFiles({"train_torcs.yaml", "torcs_policy.yaml"});
  const TorcsRunSpec spec = readTorcsRunSpec(SettingsReader(yaml));
  EXPECT_EQ(yaml->unread(), kTorcsNodeKeys);
  EXPECT_EQ(spec.experiment.environment.race.track, "road/aalborg");
  EXPECT_EQ(spec.eval_tracks, std::vector<std::string>{"paper"});
  EXPECT_EQ(spec.eval_steps, kPaperDrivingSteps);
}

// config/racing.yaml over the defaults: the progress reward and car1-trb1's 9000 rpm gearbox,
// which the code names too (kCar1Trb1RpmUpshifts), and the fastest lap kept.
TEST(RunSettings, TheRacingYamlSetsTheRewardTheGearboxAndTheKeepRule) {
  const auto racing = yamlFiles({"train_torcs.yaml", "torcs_policy.yaml", "racing.yaml"});
  const TorcsRunSpec spec = readTorcsRunSpec(SettingsReader(racing));
  EXPECT_EQ(spec.experiment.environment.task.reward.kind, TorcsRewardKind::kProgress);
  EXPECT_EQ(spec.experiment.environment.task.gearbox.upshifts, kCar1Trb1RpmUpshifts);
  EXPECT_EQ(spec.plan.keep_rule, KeepRule::kFastest);
  EXPECT_EQ(racing->unread(), kTorcsNodeKeys);
}

// A road racing configuration over the defaults: racing.yaml's reward, gearbox and keep rule with
// the downshift margin, `tracks` training tracks that leave out the paper's three (its test
// tracks), and a step budget instead of wall time, so that the run is the same on any load.
namespace {
TorcsRunSpec expectRoadRacing(const std::string& file, size_t tracks, long step_budget) {
  const auto road = yamlFiles({"train_torcs.yaml", "torcs_policy.yaml", file});
  const TorcsRunSpec spec = readTorcsRunSpec(SettingsReader(road));
  const TorcsEnvironmentConfig& environment = spec.experiment.environment;
  EXPECT_EQ(environment.task.reward.kind, TorcsRewardKind::kProgress) << file;
  EXPECT_EQ(environment.task.gearbox.upshifts, kCar1Trb1RpmUpshifts) << file;
  EXPECT_EQ(environment.task.gearbox.downshift_margin, 10.0) << file;
  EXPECT_EQ(spec.plan.keep_rule, KeepRule::kFastest) << file;
  EXPECT_EQ(environment.track_rotation.size(), tracks) << file;
  for (const std::string& track : paperTracks()) {
    EXPECT_EQ(std::count(environment.track_rotation.begin(), environment.track_rotation.end(), track), 0) << track;
  }
  EXPECT_EQ(spec.plan.step_budget, step_budget) << file;
  EXPECT_EQ(spec.plan.minutes, 0.0) << file;
  EXPECT_EQ(road->unread(), kTorcsNodeKeys) << file;
  return spec;
}
}  // namespace

// config/racing_road.yaml: six tracks, 2.2 M steps, nothing else of the package's additions.
TEST(RunSettings, TheRoadYamlTrainsOnSixTracksButThePapersForItsStepBudget) {
  const TorcsRunSpec spec = expectRoadRacing("racing_road.yaml", 6, 2200000);
  EXPECT_FALSE(spec.plan.keep_partial);
  EXPECT_EQ(spec.experiment.train.pulse_probability, 0.0);
}

// config/racing_road_pulses.yaml: eight tracks for the target's 1.8 M steps, brake pulses,
// three-step returns with the noise floor at 0.3, and keep_partial.
TEST(RunSettings, TheRoadPulsesYamlTrainsOnEightTracksWithBrakePulsesAndThreeStepReturns) {
  const TorcsRunSpec spec = expectRoadRacing("racing_road_pulses.yaml", 8, 1800000);
  EXPECT_TRUE(spec.plan.keep_partial);
  EXPECT_EQ(spec.experiment.train.pulse_probability, 0.02);
  EXPECT_EQ(spec.experiment.train.pulse_steps, 5);
  EXPECT_EQ(spec.experiment.train.n_step, 3);
  EXPECT_EQ(spec.experiment.train.min_noise_scale, 0.3);
}

// config/paper.yaml over the defaults (what --paper loads): the paper's task and gearbox whatever
// the defaults say, one race the members take turns on, the latest lapping check kept.
TEST(RunSettings, ThePaperYamlPinsTheTaskAndTakesTurnsOnOneRace) {
  const auto paper = yamlFiles({"train_torcs.yaml", "torcs_policy.yaml", "racing.yaml", "paper.yaml"});
  const TorcsRunSpec spec = readTorcsRunSpec(SettingsReader(paper));
  EXPECT_EQ(spec.experiment.environment.task.reward.kind, TorcsRewardKind::kEq14);
  EXPECT_EQ(spec.experiment.environment.task.gearbox.upshifts, kStandardUpshifts);
  EXPECT_EQ(spec.plan.envs, 1);
  EXPECT_EQ(spec.plan.keep_rule, KeepRule::kLatest);
}

TEST(RunSettings, TheRunSpecificationReadsEveryKeyOfTheShippedArmYamlButTheNodes) {
  const auto yaml = yamlFiles({"train_arm.yaml"});
  readArmRunSpec(SettingsReader(yaml));
  std::vector<std::string> node_keys = kTorcsNodeKeys;
  node_keys.erase(std::find(node_keys.begin(), node_keys.end(), "bridges_in_trainer"));  // TORCS's alone
  node_keys.insert(node_keys.begin() + 1, "env_dt");
  EXPECT_EQ(yaml->unread(), node_keys);
}

TEST(RunSettings, EveryTorcsKeyReadsBack) {
  expectEveryKeyReadsBack(torcsSettings(testing_support::shippedTorcsExperiment()), &readTorcsExperiment,
                          &torcsSettings);
  expectEveryKeyReadsBack(torcsSettings(testing_support::shippedTorcsExperiment("paper.yaml")), &readTorcsExperiment,
                          &torcsSettings);
  // The whole run specification (settings.yaml), from the paper's one race.
  SettingsList (*write)(const TorcsRunSpec&) = &runSettings;
  expectEveryKeyReadsBack(runSettings(testing_support::shippedTorcsRun("paper.yaml")), &readTorcsRunSpec, write);
}

TEST(RunSettings, EveryArmKeyReadsBack) {
  expectEveryKeyReadsBack(armSettings(testing_support::shippedArmExperiment()), &readArmExperiment, &armSettings);
  SettingsList (*write)(const ArmRunSpec&) = &runSettings;
  expectEveryKeyReadsBack(runSettings(readArmRunSpec(SettingsReader(yamlFiles({"train_arm.yaml"})))), &readArmRunSpec,
                          write);
}

TEST(RunSettings, EnvsMustBeOneOrTheMembers) {
  auto text = yamlFiles({"train_torcs.yaml", "torcs_policy.yaml"});
  text->set("envs", "2", "--flag");
  try {
    readTorcsRunSpec(SettingsReader(text));
    ADD_FAILURE() << "envs 2 of 3 members was taken";
  } catch (const SettingsError& e) {
    EXPECT_NE(std::string(e.what()).find("setting envs (from --flag) (2) must be 1"), std::string::npos) << e.what();
  }
}

// Several training tracks: a list under `track` (or a flag's comma-separated one), written back
// as a list; environment k begins k tracks into the rotation; one track stays as it was written.
TEST(RunSettings, SeveralTrainingTracksRotateOverTheEnvironments) {
  auto text = yamlFiles({"train_torcs.yaml", "torcs_policy.yaml"});
  text->set("track", "road/forza, road/street-1,road/e-track-3", "--flag");
  const TorcsRunSpec spec = readTorcsRunSpec(SettingsReader(text));
  const TorcsEnvironmentConfig& e = spec.experiment.environment;
  EXPECT_EQ(e.race.track, "road/forza");
  const std::vector<std::string> tracks{"road/forza", "road/street-1", "road/e-track-3"};
  EXPECT_EQ(trainingTracks(e), tracks);
  const SettingsList written = runSettings(spec);
  const auto track = std::find_if(written.begin(), written.end(), [](const auto& kv) { return kv.first == "track"; });
  ASSERT_NE(track, written.end());
  EXPECT_EQ(track->second, "[road/forza, road/street-1, road/e-track-3]");

  const std::vector<TorcsEnvironmentConfig> races = trainingRaces(e, 3);
  EXPECT_EQ(races[1].race.track, "road/street-1");
  EXPECT_EQ(races[1].track_rotation, (std::vector<std::string>{"road/street-1", "road/e-track-3", "road/forza"}));
  EXPECT_EQ(races[2].track_rotation.front(), "road/e-track-3");
  EXPECT_EQ(races[2].race.track, "road/e-track-3");
  EXPECT_TRUE(lapCheckRace(e, "road/forza").track_rotation.empty());

  text->set("track", "road/aalborg", "--flag");
  const TorcsRunSpec one = readTorcsRunSpec(SettingsReader(text));
  EXPECT_TRUE(one.experiment.environment.track_rotation.empty());
  EXPECT_EQ(trainingTracks(one.experiment.environment), std::vector<std::string>{"road/aalborg"});
  for (const char* bad : {"[]", "aalborg", "road/aalborg, forza"}) {
    text->set("track", bad, "--flag");
    EXPECT_THROW(readTorcsRunSpec(SettingsReader(text)), SettingsError) << bad;
  }
}

// eval_tracks: lists of tracks and the names `paper` and `road`, in the order given, each track once,
// every one installed.
TEST(RunSettings, EvaluationTrackListsExpandInTheirOrderWithoutRepeats) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bamddpg_expand_tracks_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  for (const char* track : {"road/aalborg", "road/g-track-1", "road/g-track-2", "road/forza", "dirt/dirt-1"}) {
    std::filesystem::create_directories(dir / track);
  }
  const std::string tracks = dir.string();
  const std::vector<std::string> expanded{"road/forza", "road/aalborg", "road/g-track-1", "road/g-track-2"};
  EXPECT_EQ(expandTracks({"road/forza,paper", "road"}, tracks), expanded);
  EXPECT_EQ(expandTracks({"road"}, tracks),
            (std::vector<std::string>{"road/aalborg", "road/forza", "road/g-track-1", "road/g-track-2"}));
  EXPECT_EQ(expandTracks({"dirt/dirt-1", "road/forza"}, tracks),
            (std::vector<std::string>{"dirt/dirt-1", "road/forza"}));
  for (const std::vector<std::string>& bad :
       std::vector<std::vector<std::string>>{{"road/spring"}, {"road/forza,,paper"}, {"aalborg"}, {}, {""}}) {
    EXPECT_THROW(expandTracks(bad, tracks), std::invalid_argument) << ::testing::PrintToString(bad);
  }
  EXPECT_THROW(expandTracks({"road"}, (dir / "none").string()), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

// A resume compares the settings it is given with the run's settings.yaml, key by key.
TEST(RunSettings, ChangedSettingsAreListedWithBothValues) {
  const SettingsList run = runSettings(testing_support::shippedTorcsRun());
  const std::string saved = settingsYaml(run, "a test");
  EXPECT_TRUE(changedSettings(saved, run).empty());
  SettingsList other = run;
  for (auto& [key, value] : other) {
    if (key == "gamma") value = "0.9";
  }
  EXPECT_EQ(changedSettings(saved, other), std::vector<std::string>{"gamma: 0.99 -> 0.9"});
  // An older file without a key, or with quoted strings (trainer_node's), is not a change.
  EXPECT_TRUE(changedSettings("track: \"road/aalborg\"\n", run).empty());
}

// What the resume check, a driver's policy line and the merge tool report from.
TEST(RunSettings, SettingChangesListTheKeysThatDifferOrAreMissingInTheFirstListsOrder) {
  const SettingsList list{{"b", "2"}, {"a", "1"}, {"c", "[1, 2]"}};
  EXPECT_TRUE(settingChanges(list, {{"c", "[1, 2]"}, {"a", "1"}, {"b", "2"}, {"extra", "0"}}).empty());
  const std::vector<SettingChange> changes = settingChanges(list, {{"c", "[1, 3]"}, {"a", "1"}});
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].key, "b");
  EXPECT_EQ(changes[0].value, "2");
  EXPECT_FALSE(changes[0].other.has_value());
  EXPECT_EQ(changes[1].key, "c");
  EXPECT_EQ(changes[1].value, "[1, 2]");
  EXPECT_EQ(changes[1].other, std::optional<std::string>("[1, 3]"));
}

TEST(RunSettings, NumbersReadBackExactly) {
  TorcsExperimentConfig c = testing_support::shippedTorcsExperiment();
  c.ensemble.member.tau = 0.1 + 0.2;  // 0.30000000000000004
  const std::string yaml = settingsYaml(torcsSettings(c), "a test");
  EXPECT_NE(yaml.find("tau: 0.30000000000000004\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("actor_hidden: [128, 128]\n"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.rfind("# ", 0), 0u);
  const std::string path = testing::TempDir() + "/settings_roundtrip.yaml";
  std::ofstream(path) << yaml;
  auto text = std::make_shared<TextSettings>();
  tools::loadYamlFile(path, *text);
  EXPECT_EQ(readTorcsExperiment(SettingsReader(text)).ensemble.member.tau, 0.1 + 0.2);
}

TEST(RunSettings, WrongValuesAreRefusedWithTheKeyAndWhereItCameFrom) {
  auto expectRefused = [](const std::string& key, const std::string& value, const std::string& message) {
    auto text =
        std::make_shared<TextSettings>(textSettings(torcsSettings(testing_support::shippedTorcsExperiment()), "FILE"));
    text->set(key, value, "--flag");
    try {
      readTorcsExperiment(SettingsReader(text));
      ADD_FAILURE() << key << ": " << value << " was taken";
    } catch (const SettingsError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  expectRefused("gamma", "1.5", "setting gamma (from --flag) must be in [0, 1]");
  expectRefused("members", "three", "setting members (from --flag) is 'three', not an integer");
  expectRefused("members", "3.5", "not an integer");
  expectRefused("tau", "nan", "not a finite number");
  expectRefused("twin_critics", "maybe", "not true or false");
  expectRefused("actor_hidden", "[128, x]", "not a list of integers");
  expectRefused("actor_hidden", "[]", "must be a non-empty list");
  expectRefused("reward", "speed", "must be eq14, progress or distance");
  expectRefused("gear_upshift_kmh", "[50, 80, 110]", "must be a list of 5 speeds");
  expectRefused("gear_upshift_kmh", "[50, 80, 70, 140, 170]", "must be finite, positive and ascending");
  const std::string angles_message = "must be 19 angles ascending in [-90, 90] degrees, the middle one 0";
  expectRefused("track_angles", "[-90, -45, 0, 45, 90]", angles_message);
  expectRefused("track_angles", "[-90, -75, -60, -45, -30, -20, -15, -10, -5, 1, 5, 10, 15, 20, 30, 45, 60, 75, 90]",
                angles_message);
  expectRefused("track_angles", "[-90, -75, -60, -45, -30, -20, -15, -10, -5, 0, 5, 10, 15, 20, 30, 45, 60, 95, 90]",
                angles_message);
  expectRefused("reward_center_penalty", "-1", "setting reward_center_penalty (from --flag)");
  expectRefused("brake_mapping", "linear", "must be affine or positive_part");
  expectRefused("pedals", "left_foot", "must be both or one_foot");
  expectRefused("brake_pulse_probability", "1.5", "setting brake_pulse_probability (from --flag) must be in [0, 1]");
  expectRefused("n_step", "0", "setting n_step (from --flag) must be a positive integer");
  expectRefused("policy_average_rate", "-0.001", "setting policy_average_rate (from --flag) must be in [0, 1]");
  expectRefused("actor_smoothness", "-1", "setting actor_smoothness (from --flag)");
  expectRefused("replay_capacity", "10", "(10) must be at least batch_size (64)");
  auto missing = std::make_shared<TextSettings>();
  EXPECT_THROW(readTorcsExperiment(SettingsReader(missing)), SettingsError);
}

TEST(ToolSettings, FlagsOverrideSingleKeysByNameOrAlias) {
  auto text = yamlFiles({"train_torcs.yaml", "torcs_policy.yaml"});
  tools::Flags flags({"--replay-capacity", "1000000", "--hidden", "64,32", "--noise-sigma", "0.2,0.1,0.01",
                      "--twin-critics", "0", "--port", "3001", "--stop-on-lap"},
                     {"stop-on-lap"});
  tools::applySettingFlags(flags, *text,
                           {{"hidden", {"actor_hidden", "critic_hidden"}},
                            {"noise-sigma", {"noise_steer_sigma", "noise_throttle_sigma", "noise_brake_sigma"}, true}});
  const TorcsExperimentConfig c = readTorcsExperiment(SettingsReader(text));
  EXPECT_EQ(c.replay.capacity, 1000000);
  EXPECT_EQ(c.ensemble.member.actor_hidden, (std::vector<int>{64, 32}));
  EXPECT_EQ(c.ensemble.member.critic_hidden, (std::vector<int>{64, 32}));
  EXPECT_EQ(c.train.noise[2].sigma, 0.01);
  EXPECT_FALSE(c.ensemble.member.twin_critics);
  EXPECT_EQ(c.ensemble.member.gamma,
            testing_support::shippedTorcsExperiment().ensemble.member.gamma);  // the rest: the file's
  // What names no setting is left to the tool (its own flags, or a typo it refuses).
  EXPECT_EQ(flags.text("port", ""), "3001");
  EXPECT_TRUE(flags.flag("stop-on-lap"));
  EXPECT_NO_THROW(flags.rejectUnknown());
  EXPECT_THROW(tools::Flags({"--gama", "0.9"}, {}).rejectUnknown(), std::invalid_argument);
  tools::Flags short_list({"--noise-sigma", "0.2,0.1"}, {});
  EXPECT_THROW(tools::applySettingFlags(short_list, *text, {{"noise-sigma", {"a", "b", "c"}, true}}), SettingsError);
}

TEST(ToolSettings, AFileWithAnUnknownKeyOrAnotherShapeIsRefused) {
  const std::string dir = testing::TempDir();
  auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(dir + "/" + name) << body;
    return dir + "/" + name;
  };
  TextSettings typo;
  tools::loadYamlFile(write("typo.yaml", "gamam: 0.5\n"), typo);
  try {
    tools::rejectUnreadSettings(typo);
    ADD_FAILURE() << "an unknown key was taken";
  } catch (const SettingsError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown setting gamam (from " + dir + "/typo.yaml)"), std::string::npos)
        << e.what();
  }
  TextSettings nested;
  EXPECT_THROW(tools::loadYamlFile(write("nested.yaml", "members:\n  count: 3\n"), nested), SettingsError);
  EXPECT_THROW(tools::loadYamlFile(write("list.yaml", "- 1\n- 2\n"), nested), SettingsError);
  EXPECT_THROW(tools::loadYamlFile(write("broken.yaml", "members: [3\n"), nested), SettingsError);
  EXPECT_THROW(tools::loadYamlFile(dir + "/does_not_exist.yaml", nested), SettingsError);
}
