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
#include "bamddpg/run/run_spec.h"
#include "bamddpg/run/training_session.h"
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
    "         [--step-budget 0] [--envs 1] [--force] [--quiet] [--config-dir DIR] [--KEY VALUE]\n"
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

constexpr int kPaperEvalEpisodes = 20;

std::string formatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%ldm%02lds", s / 60, s % 60);
  return buffer;
}

// The run's settings and what this process adds: the arm's URDF, where it writes, how it talks.
struct ToolRun {
  ArmRunSpec spec;
  RunPlace place;
  std::vector<std::string> args;  // the run's flags, kept in its directory for --resume
  std::string urdf;
  bool quiet = false;
};

ToolRun parseToolRun(const std::vector<std::string>& given) {
  const RunCommandLine line = runCommandLine(given, kSwitches);
  Flags flags(line.args, kSwitches);
  // config/train_arm.yaml, a resumed run's settings.yaml, then the flags.
  const auto text = std::make_shared<TextSettings>();
  loadYamlFile(flags.text("config-dir", configDirectory()) + "/train_arm.yaml", *text);
  loadRunSettings(line.resume, *text);
  applySettingFlags(flags, *text, kAliases);
  for (const std::string& key : armNodeOnlyKeys()) text->ignore(key);
  ToolRun t;
  t.spec = readArmRunSpec(SettingsReader(text));
  rejectUnreadSettings(*text);
  t.args = line.args;
  const std::string out = flags.text("out", "out/arm_seed" + std::to_string(t.spec.experiment.ensemble.seed));
  t.place.directory = line.resume.empty() ? out : line.resume;  // a run moved elsewhere resumes where it is now
  t.place.resume = !line.resume.empty();
  const bool force = flags.flag("force");        // read on a resume too: the saved flags may hold it
  t.place.overwrite = !t.place.resume && force;  // a run started with --force is resumed, not started over
  t.place.written_by = "bamddpg_arm_experiment";
  // The package's arm, beside the config directory: share/bamddpg/urdf installed, else the source's.
  t.urdf =
      flags.text("urdf", (std::filesystem::path(configDirectory()) / "../urdf/arm2d.urdf").lexically_normal().string());
  t.quiet = flags.flag("quiet");
  flags.rejectUnknown();
  if (t.spec.experiment.eval_episodes < 1) throw std::invalid_argument("--eval-episodes must be at least 1");
  return t;
}

// A progress line every 2 s: the success rate of the last 50 episodes, the critic's loss, the ETA.
class EpisodePrinter {
 public:
  EpisodePrinter(const ToolRun& t, const TrainingSession& session) : t_(t), session_(session) {}

  void operator()(const EpisodeRecord& r) {
    recent_.push_back(r.success);
    if (recent_.size() > 50) recent_.pop_front();
    const auto now = std::chrono::steady_clock::now();
    const int episodes = t_.spec.experiment.train.episodes;
    const bool last = r.episode + 1 == episodes;
    if (t_.quiet || (!last && now - last_print_ < std::chrono::seconds(2))) return;
    last_print_ = now;
    int successes = 0;
    for (bool success : recent_) successes += success;
    const double rate = r.total_steps / std::max(r.wall_seconds, 1e-9);
    const double eta = r.wall_seconds / (r.episode + 1) * (episodes - r.episode - 1);
    std::printf(
        "episode %d/%d  member %d  return %7.2f  success %3.0f%% (last %zu)  critic loss %.4f  "
        "%6.0f steps/s  ETA %s\n",
        r.episode + 1, episodes, r.member + 1, r.total_reward, 100.0 * successes / recent_.size(), recent_.size(),
        session_.run.episodeLearning().meanCriticLoss(), rate, formatDuration(eta).c_str());
    std::fflush(stdout);
  }

 private:
  const ToolRun& t_;
  const TrainingSession& session_;
  std::deque<bool> recent_;
  std::chrono::steady_clock::time_point last_print_ = std::chrono::steady_clock::now();
};

// Table 1: every subpolicy and the aggregate on the same evaluation episodes, without noise.
void writeTable1(const ToolRun& t, TrainingSession& session, ArmTask& task) {
  const ArmExperimentConfig& c = t.spec.experiment;
  const std::string& dir = t.place.directory;
  const std::vector<PolicyScore> scores = evaluatePolicies(session.ensemble, task, c.eval_episodes, c.eval_seed);
  const std::string table = scoresMarkdown(scores);
  writeTextFile(dir + "/table1.md", table);
  writeTextFile(dir + "/table1.json", scoresJson(scores));
  // The paper's Table 1 used 20 episodes: the first 20 of ours (episode k's seed depends on k only).
  if (c.eval_episodes > kPaperEvalEpisodes) {
    const std::vector<PolicyScore> paper = evaluatePolicies(session.ensemble, task, kPaperEvalEpisodes, c.eval_seed);
    writeTextFile(dir + "/table1_20.md", scoresMarkdown(paper));
    writeTextFile(dir + "/table1_20.json", scoresJson(paper));
  }
  std::cout << "\nTable 1 (seed " << c.ensemble.seed << ", " << c.eval_episodes
            << " evaluation episodes, same goals and start angles for every policy, no noise):\n"
            << table << "written: " << dir
            << "/{learning_curve.csv,checks.csv,table1.md,table1.json,run.ckpt,actors.ckpt}\n";
  const RunState& state = session.run.state();
  if (state.best >= 0) {
    std::cout << "best_actors.ckpt: the validation after " << state.checks[static_cast<size_t>(state.best)].episode
              << " episodes (keep rule " << keepRuleName(t.spec.plan.keep_rule) << ")\n";
  }
}

void printStart(const ToolRun& t, const TrainingSession& session) {
  const ArmExperimentConfig& c = t.spec.experiment;
  std::cout << "bamddpg_arm_experiment: " << c.ensemble.members << " members, " << c.train.episodes
            << " episodes, seed " << c.ensemble.seed << ", m/n " << c.replay.subsample_ratio << ", "
            << (t.spec.plan.envs == 1 ? "members taking turns" : "one environment per member") << ", urdf " << t.urdf
            << (session.run.resumed() ? ", resumed after " + std::to_string(session.run.state().episode) + " episodes"
                                      : "")
            << "\n";
}

int run(int argc, char** argv) {
  const std::vector<std::string> given(argv + 1, argv + argc);
  if (Flags(given, kSwitches).flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  const ToolRun t = parseToolRun(given);
  const ArmExperimentConfig& c = t.spec.experiment;
  const ArmGeometry geometry = armGeometryFromUrdfFile(t.urdf);
  std::vector<std::unique_ptr<ArmTask>> tasks;  // the training environments, then the checks' and the evaluation's
  std::vector<Environment*> environments;
  for (int k = 0; k < t.spec.plan.envs + 2; ++k) {
    tasks.push_back(std::make_unique<ArmTask>(geometry, c.task));
    if (k < t.spec.plan.envs) environments.push_back(tasks.back().get());
  }
  ArmTask& check_task = *tasks[tasks.size() - 2];
  const uint64_t check_seed = c.eval_seed + 1;  // episodes of their own, apart from the evaluation's
  const bool members = judgeMembers(t.spec.plan);
  Validator validate = [&](Ensemble& e, int /*failures_allowed: one environment*/) {
    return validateBySuccess(e, check_task, t.spec.check_episodes, check_seed, members);
  };
  TrainingSession session({c.ensemble, c.replay, c.train, {}}, t.spec.plan, t.place, runSettings(t.spec), environments,
                          validate);
  if (!session.run.resumed()) saveCommandLine(t.place.directory, t.args);
  printStart(t, session);
  session.run.run(EpisodePrinter(t, session), [&](const CheckRecord& k) {
    if (t.quiet) return;
    std::printf("validation after %d episodes: %s, %.1f steps on average\n", k.episode,
                k.result.passed ? "every episode reached the goal" : "not every episode reached the goal",
                k.result.steps);
  });
  writeTable1(t, session, *tasks.back());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_arm_experiment", argc, argv, run, kUsage); }
