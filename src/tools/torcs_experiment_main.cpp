// bamddpg_torcs_experiment: trains BAMDDPG on the real TORCS in one process (members take turns,
// one race per episode), then runs every subpolicy and the aggregate for one lap or 5000 steps on
// Aalborg, CG1 and CG2 and prints the Table 4 / Table 6 comparison.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "bamddpg/checkpoint.h"
#include "bamddpg/envs/torcs_environment.h"
#include "bamddpg/train.h"
#include "flags.h"

using namespace bamddpg;
using Clock = std::chrono::steady_clock;

namespace {

// Counts the wall time spent inside the simulator (reset and step), to show how much of training
// is waiting for TORCS rather than learning.
class TimedEnvironment : public Environment {
 public:
  explicit TimedEnvironment(Environment& inner) : inner_(inner) {}
  int stateSize() const override { return inner_.stateSize(); }
  int actionSize() const override { return inner_.actionSize(); }
  void reset(uint64_t seed, Scalar* state) override {
    const auto start = Clock::now();
    inner_.reset(seed, state);
    seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
  }
  StepResult step(const Scalar* action, Scalar* next) override {
    const auto start = Clock::now();
    const StepResult r = inner_.step(action, next);
    seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  }
  double seconds() const { return seconds_; }

 private:
  Environment& inner_;
  double seconds_ = 0.0;
};

const char* kUsage =
    "usage: bamddpg_torcs_experiment --race-script FILE --driver-dir DIR [--members 3] [--episodes 100]\n"
    "         [--track road/aalborg] [--port 3001] [--seed 1] [--out DIR] [--no-eval]\n";

int run(int argc, char** argv) {
  tools::Flags flags(argc, argv, {"help", "no-eval"});
  if (flags.flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  TorcsEnvironmentConfig env;
  env.race_script = flags.text("race-script", "");
  env.driver_dir = flags.text("driver-dir", "");
  env.track = flags.text("track", env.track);
  env.port = flags.number("port", env.port);
  env.laps = 1;
  env.episode.max_steps = 5000;

  EnsembleConfig ensemble_config;
  ensemble_config.members = flags.number("members", 3);
  ensemble_config.seed = flags.number<uint64_t>("seed", 1);
  DdpgConfig& m = ensemble_config.member;
  m.state_size = kTorcsStateSize;
  m.action_size = kTorcsActionSize;
  m.actor_hidden = {300, 600};
  m.critic_hidden = {300, 600};
  m.actor_optimizer.learning_rate = 1e-4;
  m.critic_optimizer.learning_rate = 1e-3;
  m.gamma = 0.99;
  m.tau = 0.001;
  m.batch_size = 64;
  ReplayConfig replay_config;
  replay_config.capacity = 100000;
  TrainConfig train;
  train.episodes = flags.number("episodes", 100);
  train.seed = ensemble_config.seed;
  train.warmup_transitions = 1000;
  // Steering explores around straight ahead; throttle around 0.8; brake mostly released.
  train.noise = {OuParams{0.6, 0.0, 0.3, 1.0}, OuParams{1.0, 0.6, 0.1, 1.0}, OuParams{1.0, -0.9, 0.05, 1.0}};
  train.noise_decay = 0.99;
  train.min_noise_scale = 0.1;
  const std::string out = flags.text("out", "out/torcs_seed" + std::to_string(ensemble_config.seed));
  const bool evaluate = !flags.flag("no-eval");
  flags.rejectUnknown();

  auto torcs = std::make_unique<TorcsEnvironment>(env);
  TimedEnvironment timed(*torcs);
  Ensemble ensemble(ensemble_config);
  CentralReplay replay(replay_config, kTorcsStateSize, kTorcsActionSize, ensemble_config.members,
                       deriveSeed(ensemble_config.seed, 77));
  ::mkdir(out.c_str(), 0755);
  std::ofstream curve(out + "/learning_curve.csv");
  if (!curve) throw std::runtime_error("cannot write into --out " + out);
  curve << "episode,member,steps,return,lap,ending,wall_time\n";
  const auto start = Clock::now();
  trainBamddpg(ensemble, replay, {&timed}, train, [&](const EpisodeRecord& r) {
    curve << r.episode << "," << r.member << "," << r.steps << "," << r.total_reward << "," << torcs->laps() << ","
          << torcsEpisodeEndName(torcs->lastEnd()) << "," << r.wall_seconds << std::endl;
    std::printf("episode %d/%d  member %d  steps %5d  return %9.1f  %s  %.0f steps/s  simulator %.0f%% of the time\n",
                r.episode + 1, train.episodes, r.member + 1, r.steps, r.total_reward, torcsEpisodeEndName(torcs->lastEnd()),
                r.total_steps / std::max(r.wall_seconds, 1e-9), 100.0 * timed.seconds() / std::max(r.wall_seconds, 1e-9));
    std::fflush(stdout);
  });
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  torcs.reset();  // ends its race: the evaluation races use the same port
  saveCheckpoint(out + "/ensemble.ckpt", ensemble);
  std::printf("trained %d episodes in %.1f s; %.1f s (%.0f%%) inside the simulator\n", train.episodes, wall,
              timed.seconds(), 100.0 * timed.seconds() / std::max(wall, 1e-9));
  if (!evaluate) return 0;

  std::string table = "| track | policy | steps | total reward | lap completed |\n| --- | --- | ---: | ---: | --- |\n";
  for (const char* track : {"road/aalborg", "road/g-track-1", "road/g-track-2"}) {
    TorcsEnvironmentConfig eval = env;
    eval.track = track;
    eval.episode.end_on_lap = true;
    TorcsEnvironment eval_env(eval);
    for (const PolicyScore& s : evaluatePolicies(ensemble, eval_env, 1, 1)) {
      char row[256];
      std::snprintf(row, sizeof(row), "| %s | %s | %.0f | %.1f | %s |\n", track, s.name.c_str(), s.average_steps,
                    s.total_reward, s.successes > 0 ? "yes" : "no");
      table += row;
    }
  }
  std::ofstream(out + "/table4.md") << table;
  std::cout << "\nTables 4 and 6 (one lap or 5000 steps, no noise):\n" << table;
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_torcs_experiment", argc, argv, run, kUsage); }
