// bamddpg_torcs_experiment: trains BAMDDPG on the real TORCS in one process (members take turns,
// one race per episode), checks the aggregate on a lap of the training track every few episodes,
// and at the end runs every subpolicy and the aggregate for one lap or the step limit on Aalborg,
// CG1 and CG2: the Table 4 / Table 6 comparison.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/torcs_experiment.h"
#include "bamddpg/run/training_run.h"
#include "bamddpg/util/text_file.h"
#include "flags.h"
#include "run_command_line.h"
#include "yaml_settings.h"

using namespace bamddpg;
using namespace bamddpg::tools;

namespace {

const char* kUsage =
    "usage: bamddpg_torcs_experiment --race-script FILE --driver-dir DIR [--members 3] [--episodes 300]\n"
    "         [--minutes 0] [--check-every 9] [--stop-on-lap] [--track road/aalborg] [--port 3001]\n"
    "         [--seed 1] [--hidden 128,128] [--actor-lr 1e-4] [--critic-lr 1e-3] [--tau 0.005]\n"
    "         [--action-repeat 4] [--reward-scale 0.0025] [--preactivation-penalty 0.01] [--threads 0]\n"
    "         [--updates-per-step 1] [--replay 100000] [--subsample-ratio 0.5] [--envs 3]\n"
    "         [--brake-keep 1] [--eval-steps 5000]\n"
    "         [--brake-mapping positive_part|affine] [--noise-mu 0,0,0] [--noise-sigma 0.3,0.1,0.05]\n"
    "         [--no-progress-steps 25] [--min-progress 2] [--twin-critics 1] [--target-noise 0.2]\n"
    "         [--target-noise-clip 0.5] [--policy-delay 2] [--keep-rule most_members|latest|fastest]\n"
    "         [--out DIR] [--force] [--keep-checks] [--no-eval] [--paper] [--config-dir DIR]\n"
    "         [--settings FILE] [--KEY VALUE]\n"
    "       bamddpg_torcs_experiment --resume DIR [--port P]\n"
    "       bamddpg_torcs_experiment --evaluate ACTORS.ckpt [--out DIR] [--port P] [--eval-steps N]\n"
    "         [--eval-tracks paper|road|LIST] [--eval-laps K] [--settings FILE]\n"
    "Settings: config/train_torcs.yaml and config/torcs_policy.yaml (the files trainer_node reads;\n"
    "  --config-dir DIR for others), then the flags: every key there also works as a flag,\n"
    "  --key-with-dashes VALUE (--replay-capacity 1000000); the short flags above are aliases.\n"
    "  --minutes M       stop training after M minutes of wall time (0: run all episodes)\n"
    "  --check-every K   every K episodes the aggregate drives one lap of the training track\n"
    "  --stop-on-lap     stop training once the aggregate completes that lap\n"
    "  --keep-rule R     which lapping check's ensemble is kept as best_actors.ckpt: most_members\n"
    "                    (each subpolicy then drives the lap alone too when the aggregate laps; the\n"
    "                    most subpolicies lapping, of equals the latest), the latest, or the fastest lap\n"
    "  --port P          training races on P and P + 1 (the spare), lap checks on P + 10; with\n"
    "                    --envs N, environment k races on P + 2k and P + 2k + 1\n"
    "  --envs N          N = --members: member k drives race k; 1: the members take turns, one race\n"
    "  --subsample-ratio R  m/n of the m-out-of-n bootstrap (1: every member learns from all data)\n"
    "  --brake-keep P    exploring, the actor's brake is applied in this share of steps (1: always)\n"
    "  --eval-steps N    the final evaluation drives N steps per policy and track (Tables 4-6)\n"
    "  --eval-tracks L   its tracks: paper (Aalborg, CG1, CG2; the default), road (all 21), or a\n"
    "                    comma-separated list of category/name\n"
    "  --eval-laps K     each drive ends after K laps (0: it drives all --eval-steps steps)\n"
    "  --noise-mu, --noise-sigma  the OU process of steer, throttle and brake (actor's [-1, 1])\n"
    "  --twin-critics, --target-noise, --policy-delay  TD3's clipped double Q, target policy\n"
    "                    smoothing and delayed actor steps, per member\n"
    "  --paper           start from the paper-faithful settings (none of this package's additions)\n"
    "  --settings FILE   a YAML file of settings over the defaults (and --paper), under the flags:\n"
    "                    config/racing.yaml is the racing configuration (docs/racing.md)\n"
    "  --force           start over in an --out that holds a run (else refused)\n"
    "  --keep-checks     keep every lap check's actors in OUT/checks/ (to compare what to keep)\n"
    "  --resume DIR      go on from DIR's last checkpoint (every --check-every episodes) with DIR's\n"
    "                    settings.yaml and flags\n"
    "                    (relative paths in them are taken from the current directory, as at the start)\n"
    "  --evaluate FILE   only the Tables 4-6 drives of FILE's ensemble, into DIR/NAME/table4.{md,json}\n"
    "                    (NAME: FILE's name without .ckpt; DIR: FILE's directory unless --out)\n"
    "The evaluation drives the best lap check's ensemble and the last one; result.json holds both.\n";

const std::set<std::string> kSwitches{"help", "no-eval", "stop-on-lap", "paper", "force", "keep-checks"};

// Everything a run is started with (the values come from the settings and flags, never from
// here); a resumed run reads its settings.yaml and flags back from its directory.
struct Settings {
  TorcsExperimentConfig c;
  int eval_steps = 0;
  std::vector<std::string> eval_tracks;  // the drives after training (or of --evaluate)
  int eval_laps = 0;                     // > 0: each drive ends after this many laps
  double minutes = 0.0;
  int check_every = 0;
  int envs = 0;  // 1: members take turns; N = members: member k drives environment k
  bool stop_on_lap = false;
  bool evaluate = true;
  bool force = false;
  bool keep_checks = false;
  KeepRule keep_rule = KeepRule::kLatest;
  std::string out;
  std::string evaluate_only;  // a checkpoint to evaluate instead of training
};

// The tool's shorter names for settings; any key also works as --key-with-dashes.
const std::vector<FlagAlias> kAliases{
    {"hidden", {"actor_hidden", "critic_hidden"}},
    {"actor-lr", {"actor_learning_rate"}},
    {"critic-lr", {"critic_learning_rate"}},
    {"preactivation-penalty", {"actor_preactivation_penalty"}},
    {"replay", {"replay_capacity"}},
    {"brake-keep", {"brake_keep_probability"}},
    {"noise-mu", {"noise_steer_mu", "noise_throttle_mu", "noise_brake_mu"}, true},
    {"noise-sigma", {"noise_steer_sigma", "noise_throttle_sigma", "noise_brake_sigma"}, true},
};

// Keys of config/train_torcs.yaml that only trainer_node reads.
const std::vector<std::string> kNodeKeys{"task",         "eval_tracks",         "resume",           "force",
                                         "step_timeout", "publish_transitions", "wait_for_recorder"};

// config/train_torcs.yaml and torcs_policy.yaml (a resumed run: the settings.yaml it wrote), then
// --paper's values, then the flags.
TextSettings resolveSettings(tools::Flags& flags, const std::string& resume) {
  TextSettings settings;
  const std::string dir = flags.text("config-dir", configDirectory());
  if (!loadRunSettings(resume, {dir + "/train_torcs.yaml", dir + "/torcs_policy.yaml"}, settings)) {
    // The tool's own keys, which the nodes do not have.
    settings.set("track", "road/aalborg", "the default");
    settings.set("eval_steps", std::to_string(kPaperDrivingSteps), "the default");
  }
  if (flags.flag("paper")) {
    for (const auto& [key, value] : torcsSettings(paperTorcsExperiment())) {
      if (key != "track") settings.set(key, value, "--paper");
    }
    // The paper-faithful runs measured so far took turns on one race and kept the latest check.
    settings.set("envs", "1", "--paper");
    settings.set("keep_rule", "latest", "--paper");
  }
  // A resumed run's settings.yaml already holds what its overlay said.
  const std::string overlay = flags.text("settings", "");
  if (!overlay.empty() && resume.empty()) loadYamlFile(overlay, settings);
  applySettingFlags(flags, settings, kAliases);
  return settings;
}

Settings parseSettings(tools::Flags& flags, const std::string& resume) {
  Settings s;
  const auto text = std::make_shared<TextSettings>(resolveSettings(flags, resume));
  for (const std::string& key : kNodeKeys) text->ignore(key);
  const SettingsReader settings(text);
  s.c = readTorcsExperiment(settings);
  TorcsExperimentConfig& c = s.c;
  TorcsEnvironmentConfig& env = c.environment;
  env.race.race_script = flags.text("race-script", "");
  env.race.driver_dir = flags.text("driver-dir", "");
  env.race.track = settings.get<std::string>("track");
  env.race.port = flags.number("port", env.race.port);
  env.spare_port = env.race.port + 1;  // the next episode's race loads there (ports P, P+1, P+10)
  s.envs = settings.positiveInt("envs");
  s.eval_steps = settings.positiveInt("eval_steps");
  s.minutes = settings.nonNegative("minutes");
  s.check_every = settings.nonNegativeInt("check_every");
  s.keep_rule = keepRuleFromName(settings.oneOf("keep_rule", {"latest", "fastest", "most_members"}));
  rejectUnreadSettings(*text);
  s.stop_on_lap = flags.flag("stop-on-lap");
  s.out = flags.text("out", "out/torcs_seed" + std::to_string(c.ensemble.seed));
  s.evaluate = !flags.flag("no-eval");
  s.force = flags.flag("force");
  s.keep_checks = flags.flag("keep-checks");
  s.evaluate_only = flags.text("evaluate", "");
  s.eval_tracks = expandTracks(flags.text("eval-tracks", "paper"));
  s.eval_laps = flags.number("eval-laps", 0);
  if (s.eval_laps < 0) throw std::invalid_argument("--eval-laps must be >= 0");
  if (!s.evaluate_only.empty() && !flags.has("out")) {
    s.out = std::filesystem::path(s.evaluate_only).parent_path().string();
    if (s.out.empty()) s.out = ".";
  }
  flags.rejectUnknown();
  if (s.envs != 1 && (s.envs != c.ensemble.members || s.envs > 5)) {
    throw std::invalid_argument("--envs must be 1 (members take turns) or --members, at most 5 (one race each)");
  }
  return s;
}

// The Tables 4-6 drives of one ensemble, written to OUT/NAME/table4.{md,json}; returns the JSON.
std::string driveTables(Ensemble& ensemble, const Settings& s, const std::string& name) {
  std::unique_ptr<TorcsEnvironment> race;
  const std::vector<DriveResult> drives = evaluateDrives(ensemble, s.eval_tracks, [&](const std::string& track) {
    race.reset();  // its ports are the next one's
    race = std::make_unique<TorcsEnvironment>(drivingRace(s.c.environment, track, s.eval_steps, s.eval_laps));
    return TorcsCar{*race, race->task()};
  });
  const std::string limit = s.eval_laps > 0 ? std::to_string(s.eval_laps) + " laps within " : "";
  std::cout << "\nTables 4-6, " << name << " (" << limit << s.eval_steps << " steps, no noise):\n"
            << writeDriveTables(drives, s.out + "/" + name);
  return driveTableJson(drives);
}

std::string checkJson(const CheckRecord& c) {
  std::ostringstream out;
  out << std::setprecision(10) << "{\"episode\": " << c.episode << ", \"total_steps\": " << c.total_steps
      << ", \"steps\": " << c.result.steps << ", \"total_reward\": " << c.result.total_reward
      << ", \"lapped\": " << (c.result.passed ? "true" : "false") << ", \"members_lapped\": " << c.result.members_passed
      << ", \"members_checked\": " << c.result.members << ", \"wall_time\": " << c.wall_seconds << "}";
  return out.str();
}

int run(int argc, char** argv) {
  const std::vector<std::string> given(argv + 1, argv + argc);
  if (Flags(given, kSwitches).flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  // A resumed run goes on exactly as it started: same settings, same directory. Only the ports
  // may move (another sweep slot); the races do not depend on them.
  const RunCommandLine line = runCommandLine(given, kSwitches, {"port"});
  const std::string& resume = line.resume;
  const std::vector<std::string>& args = line.args;
  tools::Flags flags(args, kSwitches);
  Settings s = parseSettings(flags, resume);
  if (!resume.empty()) {
    s.out = resume;
    s.force = false;  // a run started with --force is resumed, not started over
  }
  if (!s.evaluate_only.empty()) {
    Ensemble kept(ensembleConfigFor(inspectCheckpoint(s.evaluate_only)));
    loadCheckpoint(s.evaluate_only, kept);
    driveTables(kept, s, std::filesystem::path(s.evaluate_only).stem().string());
    return 0;
  }
  TorcsExperimentConfig& c = s.c;
  const TorcsEnvironmentConfig& env = c.environment;

  // The lap check races on its own port, so the training race can stay as it is meanwhile.
  TorcsEnvironmentConfig check = lapCheckRace(env, env.race.track);
  check.race.port = env.race.port + 10;
  check.spare_port = 0;
  std::vector<std::unique_ptr<TorcsEnvironment>> races;
  std::vector<Environment*> environments;
  for (const TorcsEnvironmentConfig& e : trainingRaces(env, s.envs)) {
    races.push_back(std::make_unique<TorcsEnvironment>(e));
    environments.push_back(races.back().get());
  }
  auto check_env = std::make_unique<TorcsEnvironment>(check);
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, kTorcsStateSize, kTorcsActionSize, c.ensemble.members, replaySeed(c.ensemble.seed));

  TrainingRunConfig rc;
  rc.directory = s.out;
  rc.chunk_episodes = s.check_every;
  rc.minutes = s.minutes;
  rc.stop_on_pass = s.stop_on_lap;
  rc.resume = !resume.empty();
  rc.overwrite = s.force;
  rc.checks_file = "lap_checks.csv";
  rc.keep_every_check = s.keep_checks;
  rc.keep_rule = s.keep_rule;
  // The lap check is the validation: the keep rule picks the lapping ensemble to keep (training
  // goes on and may forget; the last ensemble is saved too).
  auto lap_check = [&](Ensemble& e) {
    return validateBySuccess(e, *check_env, 1, 1, s.keep_rule == KeepRule::kMostMembers);
  };
  TrainingRun::CurveColumns columns{",laps,ending", [&](const EpisodeRecord& r) {
                                      const TorcsEnvironment& race = *races[static_cast<size_t>(r.environment)];
                                      return "," + std::to_string(race.laps()) + "," +
                                             torcsEpisodeEndName(race.lastEnd());
                                    }};
  TrainingRun training(ensemble, replay, environments, c.train, rc, lap_check, columns);
  if (training.resumed()) {
    std::printf("resumed %s after %d episodes (%.1f s of training)\n", s.out.c_str(), training.state().episode,
                training.state().wall_seconds);
  } else {
    saveCommandLine(s.out, args);  // the ports included: a resume without --port uses the same ones
    SettingsList settings = torcsSettings(c);
    settings.insert(settings.end(), {{"envs", std::to_string(s.envs)},
                                     {"check_every", std::to_string(s.check_every)},
                                     {"keep_rule", keepRuleName(s.keep_rule)},
                                     {"minutes", settingText(s.minutes)},
                                     {"eval_steps", std::to_string(s.eval_steps)}});
    writeTextFile(s.out + "/settings.yaml", settingsYaml(settings, "bamddpg_torcs_experiment"));
  }

  const int first_episode = training.state().episode;
  const double first_wall = training.elapsed();
  // The training loop's time with the simulators: stepping and starting races.
  auto simulator_seconds = [&] {
    const TrainingProfile& p = training.profile();
    return std::make_pair(p.environment_steps_s + p.race_starts_s, p.race_starts_s);
  };
  training.run(
      [&](const EpisodeRecord& r) {
        // With a time budget the episode count is only a ceiling: show the budget instead.
        char progress[64];
        if (s.minutes > 0.0) {
          std::snprintf(progress, sizeof(progress), "episode %d  %.1f/%.0f min", r.episode + 1, r.wall_seconds / 60.0,
                        s.minutes);
        } else {
          std::snprintf(progress, sizeof(progress), "episode %d/%d", r.episode + 1, c.train.episodes);
        }
        const double session = std::max(r.wall_seconds - first_wall, 1e-9);  // this process's share
        std::printf(
            "%s  member %d  steps %5d  return %8.1f  laps %d  %-17s  %.0f steps/s  "
            "simulator %.0f%% (race starts %.0f%%)  updates running %.0f%%\n",
            progress, r.member + 1, r.steps, r.total_reward, races[static_cast<size_t>(r.environment)]->laps(),
            torcsEpisodeEndName(races[static_cast<size_t>(r.environment)]->lastEnd()),
            r.total_steps / std::max(r.wall_seconds, 1e-9), 100.0 * simulator_seconds().first / session,
            100.0 * simulator_seconds().second / session, 100.0 * ensemble.learningSeconds() / session);
        std::fflush(stdout);
      },
      [&](const CheckRecord& k) {
        std::printf("lap check after %d episodes: aggregate %s after %.0f steps, eq. 14 total %.0f (%.0f s)", k.episode,
                    k.result.passed ? "COMPLETED the lap" : "did not complete the lap", k.result.steps,
                    k.result.total_reward, k.wall_seconds);
        if (k.result.members > 0)
          std::printf("; %d of %d subpolicies lapped alone", k.result.members_passed, k.result.members);
        std::printf("\n");
        if (training.state().first_pass + 1 == static_cast<int>(training.state().checks.size())) {
          std::printf("first lap-completing aggregate after %d episodes, %.1f s (%.1f min) of training\n", k.episode,
                      k.wall_seconds, k.wall_seconds / 60.0);
        }
      });
  const RunState& state = training.state();
  const double wall = training.elapsed();
  const double session = std::max(training.sessionSeconds(), 1e-9);
  const auto [simulator, race_starts] = simulator_seconds();
  const std::string breakdown = training.timeBreakdown();
  races.clear();  // ends their races
  check_env.reset();
  std::printf(
      "trained %d episodes (%d in this process), %ld steps in %.1f s; %.1f s (%.0f%%) of this process's "
      "%.1f s with the simulators, of which %.1f s starting races\n",
      state.episode, state.episode - first_episode, state.total_steps, wall, simulator, 100.0 * simulator / session,
      session, race_starts);
  // The updates run on the worker threads while this thread steps the simulator: the share of
  // the workers' time spent updating says how much of the machine went to learning.
  std::printf("member updates kept the %d worker threads busy %.0f%% of the wall time\n", ensemble.threads(),
              100.0 * ensemble.updateSeconds() / (session * ensemble.threads()));
  // Learning, not waiting: the share of this process's time (lap checks included) with no update running.
  std::printf("time outside updates: %.1f%% of %.1f s (lap checks included)\n",
              100.0 * (1.0 - ensemble.learningSeconds() / session), session);
  std::printf("where this process's time went (%s):\n%s", TrainingRun::kTimeBreakdown, breakdown.c_str());
  const CheckRecord* first = state.first_pass >= 0 ? &state.checks[static_cast<size_t>(state.first_pass)] : nullptr;
  if (first) std::printf("wall time to the first lap-completing aggregate: %.1f s\n", first->wall_seconds);
  std::ostringstream result;
  result << std::setprecision(10) << "{\"seed\": " << c.ensemble.seed << ", \"members\": " << c.ensemble.members
         << ", \"track\": \"" << env.race.track << "\", \"minutes\": " << s.minutes
         << ", \"episodes\": " << state.episode << ", \"total_steps\": " << state.total_steps
         << ", \"wall_time\": " << wall << ",\n\"first_lap\": ";
  if (first) {
    result << "{\"episode\": " << first->episode << ", \"total_steps\": " << first->total_steps
           << ", \"wall_time\": " << first->wall_seconds << "}";
  } else {
    result << "null";
  }
  result << ",\n\"keep_rule\": \"" << keepRuleName(s.keep_rule) << "\"";
  if (state.best >= 0) result << ", \"best_check\": " << state.checks[static_cast<size_t>(state.best)].episode;
  result << ",\n\"lap_checks\": [";
  for (size_t k = 0; k < state.checks.size(); ++k) result << (k ? ",\n  " : "") << checkJson(state.checks[k]);
  result << "]";
  if (s.evaluate) {
    // Tables 4-6 for the best lap check's ensemble (the one a run keeps) and the last one (does
    // training drift?).
    result << ",\n\"last\": " << driveTables(ensemble, s, "last");
    if (state.best >= 0) {
      const std::string best_path = training.path(TrainingRun::kBestActors);
      Ensemble best(ensembleConfigFor(inspectCheckpoint(best_path)));
      loadCheckpoint(best_path, best);
      const CheckRecord& kept = state.checks[static_cast<size_t>(state.best)];
      std::printf("\nbest: %s, the lap check after %d episodes (keep rule %s, %.0f steps)\n", TrainingRun::kBestActors,
                  kept.episode, keepRuleName(s.keep_rule), kept.result.steps);
      result << ",\n\"best\": " << driveTables(best, s, "best");
    } else {
      std::printf("no lap check completed a lap: no %s\n", TrainingRun::kBestActors);
      result << ",\n\"best\": null";
    }
  }
  result << "}\n";
  writeTextFile(s.out + "/result.json", result.str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_torcs_experiment", argc, argv, run, kUsage); }
