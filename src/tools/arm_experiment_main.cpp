// bamddpg_arm_experiment: trains BAMDDPG on the 2D arm and prints the Table 1 comparison.
// ROS-free: everything runs in this process.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/arm_experiment.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/training_run.h"
#include "bamddpg/util/text_file.h"
#include "flags.h"
#include "run_command_line.h"
#include "yaml_settings.h"

using namespace bamddpg;
using namespace bamddpg::tools;

namespace {

const char* kUsage =
    "usage: bamddpg_arm_experiment [--members N] [--episodes N] [--eval-episodes N] [--seed N]\n"
    "         [--out DIR] [--urdf FILE] [--threads N] [--subsample-ratio R] [--capacity N]\n"
    "         [--hidden 128,128] [--batch N] [--warmup N] [--actor-lr X] [--critic-lr X]\n"
    "         [--gamma X] [--tau X] [--sigma X] [--noise-decay X] [--check-every 25]\n"
    "         [--check-episodes 20] [--keep-rule latest|fastest|most_members] [--minutes 0]\n"
    "         [--envs 1] [--force] [--quiet] [--config-dir DIR] [--KEY VALUE]\n"
    "       bamddpg_arm_experiment --resume DIR\n"
    "Trains N DDPG members on the arm (one environment: members take turns; --envs N: member k\n"
    "drives environment k, the paper's section 4.1.2): every --check-every\n"
    "episodes the aggregate drives --check-episodes validation episodes (passed: all reach the goal;\n"
    "the keep rule picks which passed one is best_actors.ckpt) and a full checkpoint is written, so\n"
    "--resume DIR goes on after a crash as if nothing happened. Then every subpolicy and the aggregate\n"
    "run the same evaluation episodes without noise: the Table 1 comparison. Writes DIR/learning_curve.csv,\n"
    "checks.csv, table1.md, table1.json (and table1_20.* over the first 20 episodes, the paper's\n"
    "number), run.ckpt (with the replay), actors.ckpt, best_actors.ckpt.\n"
    "  --force           start over in an --out that holds a run (else refused)\n"
    "Settings: config/train_arm.yaml (the file trainer_node reads; --config-dir DIR for another),\n"
    "then the flags: every key there also works as --key-with-dashes VALUE; the short flags above\n"
    "are aliases. --resume DIR reads DIR's settings.yaml and flags.\n";

const std::set<std::string> kSwitches{"quiet", "help", "force"};

// The tool's shorter names for settings; any key also works as --key-with-dashes.
const std::vector<FlagAlias> kAliases{
    {"hidden", {"actor_hidden", "critic_hidden"}},
    {"capacity", {"replay_capacity"}},
    {"batch", {"batch_size"}},
    {"warmup", {"warmup_transitions"}},
    {"actor-lr", {"actor_learning_rate"}},
    {"critic-lr", {"critic_learning_rate"}},
    {"sigma", {"noise_sigma"}},
};

// Keys of config/train_arm.yaml that only trainer_node reads.
const std::vector<std::string> kNodeKeys{
    "task", "resume", "force", "step_timeout", "publish_transitions", "wait_for_recorder", "env_dt"};
constexpr int kPaperEvalEpisodes = 20;

std::string formatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%ldm%02lds", s / 60, s % 60);
  return buffer;
}

int run(int argc, char** argv) {
  const std::vector<std::string> given(argv + 1, argv + argc);
  if (Flags(given, kSwitches).flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  const RunCommandLine line = runCommandLine(given, kSwitches);
  Flags flags(line.args, kSwitches);
  // config/train_arm.yaml (a resumed run: the settings.yaml it wrote), then the flags.
  const auto text = std::make_shared<TextSettings>();
  loadRunSettings(line.resume, {flags.text("config-dir", configDirectory()) + "/train_arm.yaml"}, *text);
  applySettingFlags(flags, *text, kAliases);
  for (const std::string& key : kNodeKeys) text->ignore(key);
  const SettingsReader settings(text);
  ArmExperimentConfig c = readArmExperiment(settings);
  TrainingRunConfig rc;
  const std::string out = flags.text("out", "out/arm_seed" + std::to_string(c.ensemble.seed));
  rc.directory = line.resume.empty() ? out : line.resume;  // a run moved elsewhere resumes where it is now
  rc.chunk_episodes = settings.nonNegativeInt("check_every");
  const int check_episodes = settings.positiveInt("check_episodes");
  rc.keep_rule = keepRuleFromName(settings.oneOf("keep_rule", {"latest", "fastest", "most_members"}));
  rc.minutes = settings.nonNegative("minutes");
  const int envs = settings.positiveInt("envs");
  rejectUnreadSettings(*text);
  rc.resume = !line.resume.empty();
  const bool force = flags.flag("force");  // read on a resume too: the saved flags may hold it
  rc.overwrite = !rc.resume && force;
  // The package's arm, beside the config directory: share/bamddpg/urdf installed, else the source's.
  const std::string urdf =
      flags.text("urdf", (std::filesystem::path(configDirectory()) / "../urdf/arm2d.urdf").lexically_normal().string());
  const bool quiet = flags.flag("quiet");
  flags.rejectUnknown();
  if (c.eval_episodes < 1) throw std::invalid_argument("--eval-episodes must be at least 1");
  if (envs != 1 && envs != c.ensemble.members) {
    throw std::invalid_argument("--envs must be 1 (members take turns) or --members (one each)");
  }

  const ArmGeometry geometry = armGeometryFromUrdfFile(urdf);
  std::vector<std::unique_ptr<ArmTask>> train_tasks;
  std::vector<Environment*> environments;
  for (int k = 0; k < envs; ++k) {
    train_tasks.push_back(std::make_unique<ArmTask>(geometry, c.task));
    environments.push_back(train_tasks.back().get());
  }
  ArmTask check_task(geometry, c.task);
  ArmTask eval_task(geometry, c.task);
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, ArmTask::kStateSize, ArmTask::kActionSize, c.ensemble.members,
                       replaySeed(c.ensemble.seed));
  const uint64_t check_seed = c.eval_seed + 1;  // episodes of their own, apart from the evaluation's
  auto validate = [&](Ensemble& e) {
    return validateBySuccess(e, check_task, check_episodes, check_seed, rc.keep_rule == KeepRule::kMostMembers);
  };
  TrainingRun training(ensemble, replay, environments, c.train, rc, validate);
  if (!training.resumed()) {
    saveCommandLine(rc.directory, line.args);
    SettingsList settings = armSettings(c);
    settings.insert(settings.end(), {{"envs", std::to_string(envs)},
                                     {"check_every", std::to_string(rc.chunk_episodes)},
                                     {"check_episodes", std::to_string(check_episodes)},
                                     {"keep_rule", keepRuleName(rc.keep_rule)},
                                     {"minutes", settingText(rc.minutes)}});
    writeTextFile(rc.directory + "/settings.yaml", settingsYaml(settings, "bamddpg_arm_experiment"));
  }

  std::cout << "bamddpg_arm_experiment: " << c.ensemble.members << " members, " << c.train.episodes
            << " episodes, seed " << c.ensemble.seed << ", m/n " << c.replay.subsample_ratio << ", "
            << (envs == 1 ? "members taking turns" : "one environment per member") << ", urdf " << urdf
            << (training.resumed() ? ", resumed after " + std::to_string(training.state().episode) + " episodes" : "")
            << "\n";
  std::deque<bool> recent;
  auto last_print = std::chrono::steady_clock::now();
  training.run(
      [&](const EpisodeRecord& r) {
        recent.push_back(r.success);
        if (recent.size() > 50) recent.pop_front();
        const auto now = std::chrono::steady_clock::now();
        const bool last = r.episode + 1 == c.train.episodes;
        if (quiet || (!last && now - last_print < std::chrono::seconds(2))) return;
        last_print = now;
        int successes = 0;
        for (bool success : recent) successes += success;
        const double rate = r.total_steps / std::max(r.wall_seconds, 1e-9);
        const double eta = r.wall_seconds / (r.episode + 1) * (c.train.episodes - r.episode - 1);
        std::printf(
            "episode %d/%d  member %d  return %7.2f  success %3.0f%% (last %zu)  critic loss %.4f  "
            "%6.0f steps/s  ETA %s\n",
            r.episode + 1, c.train.episodes, r.member + 1, r.total_reward, 100.0 * successes / recent.size(),
            recent.size(), training.episodeLearning().meanCriticLoss(), rate, formatDuration(eta).c_str());
        std::fflush(stdout);
      },
      [&](const CheckRecord& k) {
        if (quiet) return;
        std::printf("validation after %d episodes: %s, %.1f steps on average\n", k.episode,
                    k.result.passed ? "every episode reached the goal" : "not every episode reached the goal",
                    k.result.steps);
      });

  const std::vector<PolicyScore> scores = evaluatePolicies(ensemble, eval_task, c.eval_episodes, c.eval_seed);
  const std::string table = scoresMarkdown(scores);
  writeTextFile(rc.directory + "/table1.md", table);
  writeTextFile(rc.directory + "/table1.json", scoresJson(scores));
  // The paper's Table 1 used 20 episodes: the first 20 of ours (episode k's seed depends on k only).
  if (c.eval_episodes > kPaperEvalEpisodes) {
    const std::vector<PolicyScore> paper = evaluatePolicies(ensemble, eval_task, kPaperEvalEpisodes, c.eval_seed);
    writeTextFile(rc.directory + "/table1_20.md", scoresMarkdown(paper));
    writeTextFile(rc.directory + "/table1_20.json", scoresJson(paper));
  }
  std::cout << "\nTable 1 (seed " << c.ensemble.seed << ", " << c.eval_episodes
            << " evaluation episodes, same goals and start angles for every policy, no noise):\n"
            << table << "written: " << rc.directory
            << "/{learning_curve.csv,checks.csv,table1.md,table1.json,run.ckpt,actors.ckpt}\n";
  if (training.state().best >= 0) {
    std::cout << "best_actors.ckpt: the validation after "
              << training.state().checks[static_cast<size_t>(training.state().best)].episode << " episodes (keep rule "
              << keepRuleName(rc.keep_rule) << ")\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_arm_experiment", argc, argv, run, kUsage); }
