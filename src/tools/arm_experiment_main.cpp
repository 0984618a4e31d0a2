// bamddpg_arm_experiment: trains BAMDDPG on the 2D arm and prints the Table 1 comparison.
// ROS-free: everything runs in this process.
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>

#include "bamddpg/arm_experiment.h"
#include "bamddpg/checkpoint.h"
#include "bamddpg/text_file.h"
#include "flags.h"

using namespace bamddpg;

namespace {

const char* kUsage =
    "usage: bamddpg_arm_experiment [--members N] [--episodes N] [--eval-episodes N] [--seed N]\n"
    "         [--out DIR] [--urdf FILE] [--threads N] [--subsample-ratio R] [--capacity N]\n"
    "         [--hidden 128,128] [--batch N] [--warmup N] [--actor-lr X] [--critic-lr X]\n"
    "         [--gamma X] [--tau X] [--sigma X] [--noise-decay X] [--save-replay] [--quiet]\n"
    "Trains N DDPG members on the arm (members take turns, one environment), evaluates every\n"
    "subpolicy and the aggregate on the same evaluation episodes without noise, prints the Table 1\n"
    "comparison and writes DIR/learning_curve.csv, DIR/table1.md, DIR/table1.json, DIR/ensemble.ckpt.\n";

std::string formatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%ldm%02lds", s / 60, s % 60);
  return buffer;
}

int run(int argc, char** argv) {
  tools::Flags flags(argc, argv, {"save-replay", "quiet", "help"});
  if (flags.flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  ArmExperimentConfig c = defaultArmExperiment();
  c.ensemble.members = flags.number("members", c.ensemble.members);
  c.ensemble.threads = flags.number("threads", c.ensemble.threads);
  c.ensemble.seed = flags.number<uint64_t>("seed", c.ensemble.seed);
  c.train.episodes = flags.number("episodes", c.train.episodes);
  c.eval_episodes = flags.number("eval-episodes", c.eval_episodes);
  c.replay.subsample_ratio = flags.number("subsample-ratio", c.replay.subsample_ratio);
  c.replay.capacity = flags.number<Index>("capacity", c.replay.capacity);
  c.ensemble.member.actor_hidden = flags.sizes("hidden", c.ensemble.member.actor_hidden);
  c.ensemble.member.critic_hidden = c.ensemble.member.actor_hidden;
  c.ensemble.member.batch_size = flags.number("batch", c.ensemble.member.batch_size);
  c.train.warmup_transitions = flags.number<Index>("warmup", c.train.warmup_transitions);
  c.ensemble.member.actor_optimizer.learning_rate = flags.number("actor-lr", c.ensemble.member.actor_optimizer.learning_rate);
  c.ensemble.member.critic_optimizer.learning_rate = flags.number("critic-lr", c.ensemble.member.critic_optimizer.learning_rate);
  c.ensemble.member.gamma = flags.number("gamma", c.ensemble.member.gamma);
  c.ensemble.member.tau = flags.number("tau", c.ensemble.member.tau);
  c.train.noise.front().sigma = flags.number("sigma", c.train.noise.front().sigma);
  c.train.noise_decay = flags.number("noise-decay", c.train.noise_decay);
  c.train.seed = c.ensemble.seed;
  const std::string out_dir = flags.text("out", "out/arm_seed" + std::to_string(c.ensemble.seed));
  const std::string urdf = flags.text("urdf", BAMDDPG_DEFAULT_ARM_URDF);
  const bool save_replay = flags.flag("save-replay");
  const bool quiet = flags.flag("quiet");
  flags.rejectUnknown();

  const ArmGeometry geometry = armGeometryFromUrdfFile(urdf);
  ArmTask train_task(geometry, c.task);
  ArmTask eval_task(geometry, c.task);
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, ArmTask::kStateSize, ArmTask::kActionSize, c.ensemble.members,
                       replaySeed(c.ensemble.seed));
  if (c.eval_episodes < 1) throw std::invalid_argument("--eval-episodes must be at least 1");
  ::mkdir(out_dir.c_str(), 0755);
  std::ofstream curve(out_dir + "/learning_curve.csv");
  if (!curve) throw std::runtime_error("cannot write into --out " + out_dir);
  curve << "episode,member,steps,return,success,wall_time\n";

  std::cout << "bamddpg_arm_experiment: " << c.ensemble.members << " members, " << c.train.episodes
            << " episodes, seed " << c.ensemble.seed << ", m/n " << c.replay.subsample_ratio << ", urdf " << urdf
            << "\n";
  std::deque<bool> recent;
  auto last_print = std::chrono::steady_clock::now();
  trainBamddpg(ensemble, replay, {&train_task}, c.train, [&](const EpisodeRecord& r) {
    curve << r.episode << "," << r.member << "," << r.steps << "," << r.total_reward << "," << r.success << ","
          << r.wall_seconds << "\n";
    recent.push_back(r.success);
    if (recent.size() > 50) recent.pop_front();
    const auto now = std::chrono::steady_clock::now();
    const bool last = r.episode + 1 == c.train.episodes;
    if (!quiet && (last || now - last_print > std::chrono::seconds(2))) {
      last_print = now;
      int successes = 0;
      for (bool s : recent) successes += s;
      const double rate = r.total_steps / std::max(r.wall_seconds, 1e-9);
      const double eta = r.wall_seconds / (r.episode + 1) * (c.train.episodes - r.episode - 1);
      double loss = 0.0;
      for (const UpdateStats& s : ensemble.stats()) loss += s.critic_loss / ensemble.size();
      std::printf("episode %d/%d  member %d  return %7.2f  success %3.0f%% (last %zu)  critic loss %.4f  "
                  "%6.0f steps/s  ETA %s\n",
                  r.episode + 1, c.train.episodes, r.member + 1, r.total_reward, 100.0 * successes / recent.size(),
                  recent.size(), loss, rate, formatDuration(eta).c_str());
      std::fflush(stdout);
    }
  });
  curve.close();
  saveCheckpoint(out_dir + "/ensemble.ckpt", ensemble, save_replay ? &replay : nullptr);

  const std::vector<PolicyScore> scores = evaluatePolicies(ensemble, eval_task, c.eval_episodes, c.eval_seed);
  const std::string table = scoresMarkdown(scores);
  writeTextFile(out_dir + "/table1.md", table);
  writeTextFile(out_dir + "/table1.json", scoresJson(scores));
  std::cout << "\nTable 1 (seed " << c.ensemble.seed << ", " << c.eval_episodes
            << " evaluation episodes, same goals and start angles for every policy, no noise):\n"
            << table << "written: " << out_dir << "/{learning_curve.csv,table1.md,table1.json,ensemble.ckpt}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_arm_experiment", argc, argv, run, kUsage); }
