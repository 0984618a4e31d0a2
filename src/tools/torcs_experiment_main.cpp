// bamddpg_torcs_experiment: trains BAMDDPG on the real TORCS in one process (members take turns,
// one race per episode), checks the aggregate on a lap of the training track every few episodes,
// and at the end runs every subpolicy and the aggregate for one lap or the step limit on Aalborg,
// CG1 and CG2: the Table 4 / Table 6 comparison.
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iomanip>
#include <memory>
#include <sstream>

#include "bamddpg/checkpoint.h"
#include "bamddpg/text_file.h"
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
    "         [--updates-per-step 1] [--replay 100000] [--brake-keep 1] [--eval-steps 5000]\n"
    "         [--brake-mapping positive_part|affine] [--noise-mu 0,0,0] [--noise-sigma 0.3,0.1,0.05]\n"
    "         [--no-progress-steps 25] [--min-progress 2] [--twin-critics 0|1] [--target-noise 0]\n"
    "         [--target-noise-clip 0.5] [--policy-delay 1]\n"
    "         [--out DIR] [--no-eval] [--paper]\n"
    "  --minutes M       stop training after M minutes of wall time (0: run all episodes)\n"
    "  --check-every K   every K episodes the aggregate drives one lap of the training track\n"
    "  --stop-on-lap     stop training once the aggregate completes that lap\n"
    "  --port P          training races on P and P + 1 (the spare), lap checks on P + 10\n"
    "  --brake-keep P    exploring, the actor's brake is applied in this share of steps (1: always)\n"
    "  --eval-steps N    the final evaluation drives N steps per policy and track (Tables 4-6)\n"
    "  --noise-mu, --noise-sigma  the OU process of steer, throttle and brake (actor's [-1, 1])\n"
    "  --twin-critics, --target-noise, --policy-delay  TD3's clipped double Q, target policy\n"
    "                    smoothing and delayed actor steps, per member\n"
    "  --paper           start from the paper-faithful settings (none of this package's additions)\n"
    "The evaluation drives the best lap check's ensemble and the last one; result.json holds both.\n";

int run(int argc, char** argv) {
  tools::Flags flags(argc, argv, {"help", "no-eval", "stop-on-lap", "paper"});
  if (flags.flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  // The other flags apply on top of either configuration.
  TorcsExperimentConfig c = flags.flag("paper") ? paperTorcsExperiment() : defaultTorcsExperiment();
  TorcsEnvironmentConfig& env = c.environment;
  env.race.race_script = flags.text("race-script", "");
  env.race.driver_dir = flags.text("driver-dir", "");
  env.race.track = flags.text("track", env.race.track);
  env.race.port = flags.number("port", env.race.port);
  env.spare_port = env.race.port + 1;  // the next episode's race loads there (ports P, P+1, P+10)
  env.task.action_repeat = flags.number("action-repeat", env.task.action_repeat);
  env.task.reward_scale = flags.number("reward-scale", env.task.reward_scale);
  env.task.episode.no_progress_steps = flags.number("no-progress-steps", env.task.episode.no_progress_steps);
  env.task.episode.min_progress = flags.number("min-progress", env.task.episode.min_progress);
  env.task.brake_mapping = brakeMappingFromName(flags.text("brake-mapping", brakeMappingName(env.task.brake_mapping)));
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
  c.ensemble.member.twin_critics = flags.number("twin-critics", c.ensemble.member.twin_critics ? 1 : 0) != 0;
  c.ensemble.member.target_noise = flags.number("target-noise", c.ensemble.member.target_noise);
  c.ensemble.member.target_noise_clip = flags.number("target-noise-clip", c.ensemble.member.target_noise_clip);
  c.ensemble.member.policy_delay = flags.number("policy-delay", c.ensemble.member.policy_delay);
  c.train.episodes = flags.number("episodes", c.train.episodes);
  c.train.seed = c.ensemble.seed;
  c.train.updates_per_step = flags.number("updates-per-step", c.train.updates_per_step);
  c.train.gate_keep_probability = flags.number("brake-keep", c.train.gate_keep_probability);
  c.replay.capacity = flags.number("replay", c.replay.capacity);
  std::vector<double> noise_mu, noise_sigma;
  for (const OuParams& p : c.train.noise) {
    noise_mu.push_back(p.mu);
    noise_sigma.push_back(p.sigma);
  }
  noise_mu = flags.numbers("noise-mu", noise_mu);
  noise_sigma = flags.numbers("noise-sigma", noise_sigma);
  for (size_t d = 0; d < c.train.noise.size(); ++d) {
    c.train.noise[d].mu = noise_mu[d];
    c.train.noise[d].sigma = noise_sigma[d];
  }
  const int eval_steps = flags.number("eval-steps", kPaperDrivingSteps);
  const double minutes = flags.number("minutes", 0.0);
  const int check_every = flags.number("check-every", 9);
  const bool stop_on_lap = flags.flag("stop-on-lap");
  const std::string out = flags.text("out", "out/torcs_seed" + std::to_string(c.ensemble.seed));
  const bool evaluate = !flags.flag("no-eval");
  flags.rejectUnknown();
  if (check_every < 0) throw std::invalid_argument("--check-every must be >= 0");
  if (!(minutes >= 0.0)) throw std::invalid_argument("--minutes must be >= 0");
  if (eval_steps < 1) throw std::invalid_argument("--eval-steps must be >= 1");

  // The lap check races on its own port, so the training race can stay as it is meanwhile.
  TorcsEnvironmentConfig check = lapCheckRace(env, env.race.track);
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
  int first_lap_episode = -1;
  long first_lap_steps = -1;
  std::ostringstream check_json;  // the lap checks, for result.json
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
    check_json << (check_json.tellp() > 0 ? ",\n  " : "") << "{\"episode\": " << episode << ", \"total_steps\": "
               << total_steps << ", \"steps\": " << lap.average_steps << ", \"total_reward\": " << lap.total_reward
               << ", \"lapped\": " << (lapped ? "true" : "false") << ", \"wall_time\": " << elapsed() << "}";
    std::printf("lap check after %d episodes: aggregate %s after %.0f steps, eq. 14 total %.0f (%.0f s)\n", episode,
                lapped ? "COMPLETED the lap" : "did not complete the lap", lap.average_steps, lap.total_reward,
                elapsed());
    saveCheckpoint(out + "/ensemble.ckpt", ensemble);
    if (lapped && first_lap_s < 0.0) {
      first_lap_s = elapsed();
      first_lap_episode = episode;
      first_lap_steps = total_steps;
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
  std::ostringstream result;
  result << std::setprecision(10) << "{\"seed\": " << c.ensemble.seed << ", \"members\": " << c.ensemble.members
         << ", \"track\": \"" << env.race.track << "\", \"minutes\": " << minutes << ", \"episodes\": " << episode
         << ", \"total_steps\": " << total_steps << ", \"wall_time\": " << wall << ",\n\"first_lap\": ";
  if (first_lap_episode >= 0) {
    result << "{\"episode\": " << first_lap_episode << ", \"total_steps\": " << first_lap_steps
           << ", \"wall_time\": " << first_lap_s << "}";
  } else {
    result << "null";
  }
  result << ",\n\"lap_checks\": [" << check_json.str() << "]";
  if (evaluate) {
    // Tables 4-6 for the best lap check's ensemble (the one a run keeps) and the last one (does
    // training drift?).
    std::unique_ptr<TorcsEnvironment> race;
    auto drive_all = [&](Ensemble& evaluated, const std::string& name) {
      const std::vector<DriveResult> drives = evaluateDrives(evaluated, paperTracks(), [&](const std::string& track) {
        race.reset();  // its ports are the next one's
        race = std::make_unique<TorcsEnvironment>(drivingRace(env, track, eval_steps));
        return TorcsCar{*race, race->task()};
      });
      std::cout << "\nTables 4-6, " << name << " (" << eval_steps << " steps, no noise):\n"
                << writeDriveTables(drives, out + "/" + name);
      return driveTableJson(drives);
    };
    result << ",\n\"last\": " << drive_all(ensemble, "last");
    if (best_lap_steps >= 0.0) {
      Ensemble best(ensembleConfigFor(inspectCheckpoint(out + "/best_actors.ckpt")));
      loadCheckpoint(out + "/best_actors.ckpt", best);
      std::printf("\nbest: best_actors.ckpt, the fastest lap check (%.0f steps)\n", best_lap_steps);
      result << ",\n\"best\": " << drive_all(best, "best");
    } else {
      std::printf("no lap check completed a lap: no best_actors.ckpt\n");
      result << ",\n\"best\": null";
    }
  }
  result << "}\n";
  writeTextFile(out + "/result.json", result.str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_torcs_experiment", argc, argv, run, kUsage); }
