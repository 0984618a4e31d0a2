// bamddpg_torcs_experiment: trains BAMDDPG on the real TORCS in one process (members take turns,
// one race per episode), checks the aggregate on a lap of the training track every few episodes,
// and at the end runs every subpolicy and the aggregate for one lap or the step limit on Aalborg,
// CG1 and CG2: the Table 4 / Table 6 comparison.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "bamddpg/checkpoint.h"
#include "bamddpg/torcs_experiment.h"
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
    reset_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
  }
  StepResult step(const Scalar* action, Scalar* next) override {
    const auto start = Clock::now();
    const StepResult r = inner_.step(action, next);
    seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  }
  double seconds() const { return seconds_ + reset_seconds_; }
  double resetSeconds() const { return reset_seconds_; }

 private:
  Environment& inner_;
  double seconds_ = 0.0;
  double reset_seconds_ = 0.0;
};

const char* kUsage =
    "usage: bamddpg_torcs_experiment --race-script FILE --driver-dir DIR [--members 3] [--episodes 300]\n"
    "         [--minutes 0] [--check-every 9] [--stop-on-lap] [--track road/aalborg] [--port 3001]\n"
    "         [--seed 1] [--hidden 128,128] [--actor-lr 1e-4] [--critic-lr 1e-3] [--tau 0.005]\n"
    "         [--action-repeat 4] [--reward-scale 0.0025] [--preactivation-penalty 0.01] [--threads 0]\n"
    "         [--updates-per-step 1]\n"
    "         [--out DIR] [--no-eval]\n"
    "  --minutes M       stop training after M minutes of wall time (0: run all episodes)\n"
    "  --check-every K   every K episodes the aggregate drives one lap of the training track\n"
    "  --stop-on-lap     stop training once the aggregate completes that lap\n"
    "  --port P          training races on P and P + 1 (the spare), lap checks on P + 10\n";

int run(int argc, char** argv) {
  tools::Flags flags(argc, argv, {"help", "no-eval", "stop-on-lap"});
  if (flags.flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  TorcsExperimentConfig c = defaultTorcsExperiment();
  TorcsEnvironmentConfig& env = c.environment;
  env.race.race_script = flags.text("race-script", "");
  env.race.driver_dir = flags.text("driver-dir", "");
  env.race.track = flags.text("track", env.race.track);
  env.race.port = flags.number("port", env.race.port);
  env.spare_port = env.race.port + 1;  // the next episode's race loads there (ports P, P+1, P+10)
  env.task.action_repeat = flags.number("action-repeat", env.task.action_repeat);
  env.task.reward_scale = flags.number("reward-scale", env.task.reward_scale);
  c.ensemble.members = flags.number("members", c.ensemble.members);
  c.ensemble.seed = flags.number<uint64_t>("seed", 1);
  c.ensemble.threads = flags.number("threads", c.ensemble.threads);
  c.ensemble.member.actor_hidden = flags.sizes("hidden", c.ensemble.member.actor_hidden);
  c.ensemble.member.critic_hidden = c.ensemble.member.actor_hidden;
  c.ensemble.member.actor_optimizer.learning_rate =
      flags.number("actor-lr", c.ensemble.member.actor_optimizer.learning_rate);
  c.ensemble.member.critic_optimizer.learning_rate =
      flags.number("critic-lr", c.ensemble.member.critic_optimizer.learning_rate);
  c.ensemble.member.tau = flags.number("tau", c.ensemble.member.tau);
  c.ensemble.member.actor_preactivation_penalty =
      flags.number("preactivation-penalty", c.ensemble.member.actor_preactivation_penalty);
  c.train.episodes = flags.number("episodes", c.train.episodes);
  c.train.seed = c.ensemble.seed;
  c.train.updates_per_step = flags.number("updates-per-step", c.train.updates_per_step);
  const double minutes = flags.number("minutes", 0.0);
  const int check_every = flags.number("check-every", 9);
  const bool stop_on_lap = flags.flag("stop-on-lap");
  const std::string out = flags.text("out", "out/torcs_seed" + std::to_string(c.ensemble.seed));
  const bool evaluate = !flags.flag("no-eval");
  flags.rejectUnknown();
  if (check_every < 0) throw std::invalid_argument("--check-every must be >= 0");
  if (!(minutes >= 0.0)) throw std::invalid_argument("--minutes must be >= 0");

  // The lap check races on its own port, so the training race can stay as it is meanwhile.
  TorcsEnvironmentConfig check = evaluationRace(env, env.race.track);
  check.race.port = env.race.port + 10;
  check.spare_port = 0;
  auto torcs = std::make_unique<TorcsEnvironment>(env);
  auto check_env = std::make_unique<TorcsEnvironment>(check);
  TimedEnvironment timed(*torcs);
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, kTorcsStateSize, kTorcsActionSize, c.ensemble.members,
                       replaySeed(c.ensemble.seed));
  ::mkdir(out.c_str(), 0755);
  std::ofstream curve(out + "/learning_curve.csv");
  std::ofstream checks(out + "/lap_checks.csv");
  if (!curve || !checks) throw std::runtime_error("cannot write into --out " + out);
  curve << "episode,member,steps,return,laps,ending,wall_time\n";
  checks << "episode,steps,total_reward,lap_completed,wall_time\n";

  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  double first_lap_s = -1.0;
  // The lap check is the validation: the ensemble that lapped fastest is the one evaluated at the
  // end (training goes on and may forget; the last ensemble is saved too).
  double best_lap_steps = -1.0;
  long total_steps = 0;
  int episode = 0;
  double training_s = 0.0;  // wall time in trainBamddpg, without the lap checks
  // Trains in chunks of check_every episodes: the lap check and the stop conditions sit between.
  while (episode < c.train.episodes && (minutes == 0.0 || elapsed() < minutes * 60.0)) {
    TrainConfig chunk = c.train;
    chunk.first_episode = episode;
    chunk.episodes = std::min(check_every > 0 ? check_every : c.train.episodes, c.train.episodes - episode);
    const double chunk_start = elapsed();
    trainBamddpg(ensemble, replay, {&timed}, chunk, [&](const EpisodeRecord& r) {
      total_steps += r.steps;
      curve << r.episode << "," << r.member << "," << r.steps << "," << r.total_reward << "," << torcs->laps() << ","
            << torcsEpisodeEndName(torcs->lastEnd()) << "," << elapsed() << std::endl;
      // With a time budget the episode count is only a ceiling: show the budget instead.
      char progress[64];
      if (minutes > 0.0) {
        std::snprintf(progress, sizeof(progress), "episode %d  %.1f/%.0f min", r.episode + 1, elapsed() / 60.0, minutes);
      } else {
        std::snprintf(progress, sizeof(progress), "episode %d/%d", r.episode + 1, c.train.episodes);
      }
      std::printf("%s  member %d  steps %5d  return %8.1f  laps %d  %-17s  %.0f steps/s  "
                  "simulator %.0f%% (race starts %.0f%%)  updates running %.0f%%\n",
                  progress, r.member + 1, r.steps, r.total_reward, torcs->laps(),
                  torcsEpisodeEndName(torcs->lastEnd()), total_steps / std::max(elapsed(), 1e-9),
                  100.0 * timed.seconds() / std::max(elapsed(), 1e-9),
                  100.0 * timed.resetSeconds() / std::max(elapsed(), 1e-9),
                  100.0 * ensemble.learningSeconds() / std::max(elapsed(), 1e-9));
      std::fflush(stdout);
    });
    ensemble.synchronize();
    training_s += elapsed() - chunk_start;
    episode += chunk.episodes;
    if (check_every == 0) continue;
    const PolicyScore lap = evaluatePolicy(ensemble, *check_env, ensemble.size(), 1, 1);
    const bool lapped = lap.successes > 0;
    checks << episode << "," << lap.average_steps << "," << lap.total_reward << "," << (lapped ? 1 : 0) << ","
           << elapsed() << std::endl;
    std::printf("lap check after %d episodes: aggregate %s after %.0f steps, eq. 14 total %.0f (%.0f s)\n", episode,
                lapped ? "COMPLETED the lap" : "did not complete the lap", lap.average_steps, lap.total_reward,
                elapsed());
    saveCheckpoint(out + "/ensemble.ckpt", ensemble);
    if (lapped && first_lap_s < 0.0) {
      first_lap_s = elapsed();
      saveActors(out + "/first_lap_actors.ckpt", ensemble);
      std::printf("first lap-completing aggregate after %d episodes, %.1f s (%.1f min) of training\n", episode,
                  first_lap_s, first_lap_s / 60.0);
    }
    if (lapped && (best_lap_steps < 0.0 || lap.average_steps < best_lap_steps)) {
      best_lap_steps = lap.average_steps;
      saveActors(out + "/best_actors.ckpt", ensemble);
    }
    if (lapped && stop_on_lap) break;
  }
  const double wall = elapsed();
  torcs.reset();  // ends its race
  check_env.reset();
  saveCheckpoint(out + "/ensemble.ckpt", ensemble);
  saveActors(out + "/actors.ckpt", ensemble);
  std::printf("trained %d episodes, %ld steps in %.1f s; %.1f s (%.0f%%) inside the simulator, of which %.1f s starting "
              "races\n", episode, total_steps, wall, timed.seconds(), 100.0 * timed.seconds() / std::max(wall, 1e-9),
              timed.resetSeconds());
  // The updates run on the worker threads while this thread steps the simulator: the share of
  // the workers' time spent updating says how much of the machine went to learning.
  std::printf("member updates kept the %d worker threads busy %.0f%% of the wall time\n", ensemble.threads(),
              100.0 * ensemble.updateSeconds() / std::max(wall * ensemble.threads(), 1e-9));
  // Learning, not waiting: the share of the training time (lap checks aside) when no update ran.
  std::printf("time outside updates: %.1f%% of %.1f s of training (no update running)\n",
              100.0 * (1.0 - ensemble.learningSeconds() / std::max(training_s, 1e-9)), training_s);
  if (first_lap_s >= 0.0) std::printf("wall time to the first lap-completing aggregate: %.1f s\n", first_lap_s);
  if (!evaluate) return 0;

  Ensemble* evaluated = &ensemble;
  std::unique_ptr<Ensemble> best;
  if (best_lap_steps >= 0.0) {
    best = std::make_unique<Ensemble>(ensembleConfigFor(inspectCheckpoint(out + "/best_actors.ckpt")));
    loadCheckpoint(out + "/best_actors.ckpt", *best);
    evaluated = best.get();
    std::printf("evaluating best_actors.ckpt (the fastest lap check, %.0f steps)\n", best_lap_steps);
  } else {
    std::printf("no lap check completed a lap: evaluating the last ensemble\n");
  }
  std::unique_ptr<TorcsEnvironment> race;
  const std::string table =
      writeLapTables(evaluateLaps(*evaluated, paperTracks(),
                                  [&](const std::string& track) -> Environment& {
                                    race.reset();  // its ports are the next one's
                                    race = std::make_unique<TorcsEnvironment>(evaluationRace(env, track));
                                    return *race;
                                  }),
                     out);
  std::cout << "\nTables 4 and 6 (one lap or " << env.task.episode.max_steps << " steps, no noise):\n" << table;
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_torcs_experiment", argc, argv, run, kUsage); }
