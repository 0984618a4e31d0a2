// bamddpg_torcs_experiment: trains BAMDDPG on the real TORCS in one process (one race per member,
// or one the members take turns on), checks the aggregate on a lap of each training track every few
// episodes, and at the end drives every subpolicy and the aggregate on the evaluation tracks: the
// Tables 4-6 comparison.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/checkpoint_policy.h"
#include "bamddpg/run/run_spec.h"
#include "bamddpg/run/torcs_experiment.h"
#include "bamddpg/run/training_session.h"
#include "bamddpg/util/text_file.h"
#include "flags.h"
#include "run_command_line.h"
#include "yaml_settings.h"

using namespace bamddpg;
using namespace bamddpg::tools;

namespace {

const char* kUsage =
    "usage: bamddpg_torcs_experiment --race-script FILE --driver-dir DIR [--members 3] [--episodes 300]\n"
    "         [--minutes 0] [--step-budget 0] [--check-every 9] [--stop-on-lap]\n"
    "         [--track road/aalborg|LIST] [--port 3001] [--seed 1] [--hidden 128,128]\n"
    "         [--actor-lr 1e-4] [--critic-lr 1e-3] [--tau 0.005]\n"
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
    "  --step-budget S   stop training at the first lap check after S steps (the same on any load)\n"
    "  --track T         the training track; a comma-separated list: the episodes of each race\n"
    "                    take the tracks in turn (race k begins at the k-th)\n"
    "  --check-every K   every K episodes the aggregate drives one lap of each training track\n"
    "  --stop-on-lap     stop training once the aggregate completes them\n"
    "  --keep-rule R     which lapping check's ensemble is kept as best_actors.ckpt: most_members\n"
    "                    (each subpolicy then drives the lap alone too when the aggregate laps; the\n"
    "                    most subpolicies lapping, of equals the latest), the latest, or the fastest lap\n"
    "  --keep-partial true  until a check laps every training track, keep the one lapping the most\n"
    "                    (of equals the latest); the check then drives on past a failed track\n"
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
    "  --paper           start from the paper's settings (config/paper.yaml: plain DDPG members, the\n"
    "                    paper's brake and episode end, one race the members take turns on)\n"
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

// The run's settings and what this process adds: where its races are, where it writes.
struct ToolRun {
  TorcsRunSpec spec;
  RunPlace place;
  std::vector<std::string> args;         // the run's flags, kept in its directory for --resume
  std::vector<std::string> eval_tracks;  // spec.eval_tracks expanded
  bool evaluate = true;
  std::string evaluate_only;  // a checkpoint to evaluate instead of training
  std::string out() const { return place.directory; }
};

// config/train_torcs.yaml and torcs_policy.yaml, then a new run's --paper (config/paper.yaml) and
// --settings FILE, or a resumed run's settings.yaml (which holds what they said), then the flags.
TextSettings resolveSettings(Flags& flags, const std::string& resume) {
  TextSettings settings;
  const std::string dir = flags.text("config-dir", configDirectory());
  for (const char* file : {"/train_torcs.yaml", "/torcs_policy.yaml"}) loadYamlFile(dir + file, settings);
  const bool resumed = loadRunSettings(resume, settings);
  if (!resumed && flags.flag("paper")) loadYamlFile(dir + "/paper.yaml", settings);
  const std::string overlay = flags.text("settings", "");
  if (!resumed && !overlay.empty()) loadYamlFile(overlay, settings);
  applySettingFlags(flags, settings, kAliases);
  return settings;
}

ToolRun parseToolRun(const std::vector<std::string>& given) {
  // A resumed run goes on exactly as it started: same settings, same directory. Only the ports
  // may move (another sweep slot); the races do not depend on them.
  const RunCommandLine line = runCommandLine(given, kSwitches, {"port"});
  Flags flags(line.args, kSwitches);
  ToolRun t;
  t.args = line.args;
  const auto text = std::make_shared<TextSettings>(resolveSettings(flags, line.resume));
  for (const std::string& key : torcsNodeOnlyKeys()) text->ignore(key);
  t.spec = readTorcsRunSpec(SettingsReader(text));
  rejectUnreadSettings(*text);
  TorcsRaceConfig& race = t.spec.experiment.environment.race;
  race.race_script = flags.text("race-script", "");
  race.driver_dir = flags.text("driver-dir", "");
  race.port = flags.number("port", race.port);
  t.spec.experiment.environment.spare_port = race.port + 1;  // the next episode's race loads there
  if (!t.spec.eval_tracks.empty()) t.eval_tracks = expandTracks(t.spec.eval_tracks);
  t.evaluate = !flags.flag("no-eval") && !t.eval_tracks.empty();
  t.evaluate_only = flags.text("evaluate", "");
  t.place.directory = flags.text("out", "out/torcs_seed" + std::to_string(t.spec.experiment.ensemble.seed));
  if (!t.evaluate_only.empty() && !flags.has("out")) {
    t.place.directory = std::filesystem::path(t.evaluate_only).parent_path().string();
    if (t.place.directory.empty()) t.place.directory = ".";
  }
  if (!line.resume.empty()) t.place.directory = line.resume;  // a run moved elsewhere resumes where it is now
  t.place.resume = !line.resume.empty();
  const bool force = flags.flag("force");        // read on a resume too: the saved flags may hold it
  t.place.overwrite = !t.place.resume && force;  // a run started with --force is resumed, not started over
  t.place.stop_on_pass = flags.flag("stop-on-lap");
  t.place.keep_every_check = flags.flag("keep-checks");
  t.place.checks_file = "lap_checks.csv";
  t.place.written_by = "bamddpg_torcs_experiment";
  flags.rejectUnknown();
  // Environment k races on P + 2k and P + 2k + 1, the lap check on P + 10.
  if (t.spec.plan.envs > 5) throw std::invalid_argument("--envs: at most 5 races (ports P to P + 9)");
  return t;
}

// The training races, and the lap check's race on a port of its own, so that a training race
// can stay as it is meanwhile.
struct Races {
  explicit Races(const TorcsRunSpec& spec) {
    const TorcsEnvironmentConfig& env = spec.experiment.environment;
    for (const TorcsEnvironmentConfig& e : trainingRaces(env, spec.plan.envs)) {
      training.push_back(std::make_unique<TorcsEnvironment>(e));
      environments.push_back(training.back().get());
    }
    TorcsEnvironmentConfig check = lapCheckRace(env, env.race.track);
    check.race.port = env.race.port + 10;
    check.spare_port = 0;
    lap_check = std::make_unique<TorcsEnvironment>(check);
    check_tracks = trainingTracks(env);
  }
  // A lap of each training track, in the lap check's race.
  Validation checkLaps(Ensemble& ensemble, bool members, int failures_allowed) {
    return validateOnTracks(ensemble, *lap_check, check_tracks, members, failures_allowed);
  }
  const TorcsEnvironment& of(const EpisodeRecord& r) const { return *training[static_cast<size_t>(r.environment)]; }
  void close() {  // ends their races
    training.clear();
    lap_check.reset();
  }

  std::vector<std::unique_ptr<TorcsEnvironment>> training;
  std::vector<Environment*> environments;
  std::unique_ptr<TorcsEnvironment> lap_check;
  std::vector<std::string> check_tracks;
};

// The Tables 4-6 drives of one ensemble, written to OUT/NAME/table4.{md,json}; returns the JSON.
std::string driveTables(Ensemble& ensemble, const ToolRun& t, const std::string& name) {
  const TorcsRunSpec& s = t.spec;
  std::unique_ptr<TorcsEnvironment> race;
  const std::vector<DriveResult> drives = evaluateDrives(ensemble, t.eval_tracks, [&](const std::string& track) {
    race.reset();  // its ports are the next one's
    race = std::make_unique<TorcsEnvironment>(drivingRace(s.experiment.environment, track, s.eval_steps, s.eval_laps));
    return TorcsCar{*race, race->task()};
  });
  const std::string limit = s.eval_laps > 0 ? std::to_string(s.eval_laps) + " laps within " : "";
  std::cout << "\nTables 4-6, " << name << " (" << limit << s.eval_steps << " steps, no noise):\n"
            << writeDriveTables(drives, t.out() + "/" + name);
  return driveTableJson(drives);
}

// A checkpoint that stores its policy drives with it, whatever the settings say.
int evaluateOnly(ToolRun t) {
  const CheckpointInfo info = inspectCheckpoint(t.evaluate_only);
  const DrivingPolicy policy = drivingPolicy(t.evaluate_only, info, t.spec.experiment.environment.task);
  t.spec.experiment.environment.task = policy.task;
  std::cout << describeDrivingPolicy(t.evaluate_only, policy) << "\n";
  Ensemble kept(ensembleConfigFor(info));
  loadCheckpoint(t.evaluate_only, kept);
  driveTables(kept, t, std::filesystem::path(t.evaluate_only).stem().string());
  return 0;
}

// One line per episode: progress against the budget, the episode, and where the time went.
class EpisodePrinter {
 public:
  EpisodePrinter(const ToolRun& t, const TrainingSession& session, const Races& races)
      : t_(t), session_(session), races_(races), first_wall_(session.run.elapsed()) {}

  void operator()(const EpisodeRecord& r) const {
    // With a time budget the episode count is only a ceiling: show the budget instead.
    char progress[64];
    if (t_.spec.plan.minutes > 0.0) {
      std::snprintf(progress, sizeof(progress), "episode %d  %.1f/%.0f min", r.episode + 1, r.wall_seconds / 60.0,
                    t_.spec.plan.minutes);
    } else {
      std::snprintf(progress, sizeof(progress), "episode %d/%d", r.episode + 1, t_.spec.experiment.train.episodes);
    }
    const double session = std::max(r.wall_seconds - first_wall_, 1e-9);  // this process's share
    const TrainingProfile& p = session_.run.profile();
    const TorcsEnvironment& race = races_.of(r);
    std::printf(
        "%s  member %d%s%s  steps %5d  return %8.1f  laps %d  %-17s  %.0f steps/s  "
        "simulator %.0f%% (race starts %.0f%%)  updates running %.0f%%\n",
        progress, r.member + 1, races_.check_tracks.size() > 1 ? "  " : "",
        races_.check_tracks.size() > 1 ? race.track().c_str() : "", r.steps, r.total_reward, race.laps(),
        torcsEpisodeEndName(race.lastEnd()), r.total_steps / std::max(r.wall_seconds, 1e-9),
        100.0 * (p.environment_steps_s + p.race_starts_s) / session, 100.0 * p.race_starts_s / session,
        100.0 * session_.ensemble.learningSeconds() / session);
    std::fflush(stdout);
  }

 private:
  const ToolRun& t_;
  const TrainingSession& session_;
  const Races& races_;
  double first_wall_;
};

// A check of several tracks passes when every one is lapped. It stops once it can no longer be
// kept (at the first failure, or with keep_partial once it cannot tie the kept one's count), so
// a count short of all may leave tracks undriven.
void printCheck(const TrainingSession& session, const CheckRecord& k, size_t tracks) {
  std::string verdict = k.result.passed ? "COMPLETED the lap" : "did not complete the lap";
  if (tracks > 1) {
    verdict = k.result.passed ? "LAPPED every track"
                              : "lapped " + std::to_string(k.result.environments_passed) + " of " +
                                    std::to_string(tracks) + " tracks";
  }
  std::printf("lap check after %d episodes: aggregate %s after %.0f steps, eq. 14 total %.0f (%.0f s)", k.episode,
              verdict.c_str(), k.result.steps, k.result.total_reward, k.wall_seconds);
  if (k.result.members > 0)
    std::printf("; %d of %d subpolicies lapped alone", k.result.members_passed, k.result.members);
  std::printf("\n");
  const RunState& state = session.run.state();
  if (state.first_pass + 1 == static_cast<int>(state.checks.size())) {
    std::printf("first lap-completing aggregate after %d episodes, %.1f s (%.1f min) of training\n", k.episode,
                k.wall_seconds, k.wall_seconds / 60.0);
  }
}

// Where this process's time went: the simulators, the updates, the rest.
void printTimeSummary(const TrainingSession& session, int first_episode) {
  const RunState& state = session.run.state();
  const TrainingProfile& p = session.run.profile();
  const double seconds = std::max(session.run.sessionSeconds(), 1e-9);
  const double simulator = p.environment_steps_s + p.race_starts_s;
  std::printf(
      "trained %d episodes (%d in this process), %ld steps in %.1f s; %.1f s (%.0f%%) of this process's "
      "%.1f s with the simulators, of which %.1f s starting races\n",
      state.episode, state.episode - first_episode, state.total_steps, session.run.elapsed(), simulator,
      100.0 * simulator / seconds, seconds, p.race_starts_s);
  // The updates run on the worker threads while this thread steps the simulator: the share of
  // the workers' time spent updating says how much of the machine went to learning.
  const Ensemble& e = session.ensemble;
  std::printf("member updates kept the %d worker threads busy %.0f%% of the wall time\n", e.threads(),
              100.0 * e.updateSeconds() / (seconds * e.threads()));
  std::printf("time outside updates: %.1f%% of %.1f s (lap checks included)\n",
              100.0 * (1.0 - e.learningSeconds() / seconds), seconds);
  std::printf("where this process's time went (%s):\n%s", TrainingRun::kTimeBreakdown,
              session.run.timeBreakdown().c_str());
}

std::string checkJson(const CheckRecord& c) {
  std::ostringstream out;
  out << std::setprecision(10) << "{\"episode\": " << c.episode << ", \"total_steps\": " << c.total_steps
      << ", \"steps\": " << c.result.steps << ", \"total_reward\": " << c.result.total_reward
      << ", \"lapped\": " << (c.result.passed ? "true" : "false") << ", \"members_lapped\": " << c.result.members_passed
      << ", \"members_checked\": " << c.result.members << ", \"tracks_lapped\": " << c.result.environments_passed
      << ", \"tracks\": " << c.result.environments << ", \"wall_time\": " << c.wall_seconds << "}";
  return out.str();
}

std::string jsonList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", \"" : "\"") + items[i] + "\"";
  return out + "]";
}

// result.json's training part: the run, its first lap, its lap checks.
std::string trainingJson(const ToolRun& t, const TrainingSession& session) {
  const RunState& state = session.run.state();
  const TorcsExperimentConfig& c = t.spec.experiment;
  std::ostringstream result;
  result << std::setprecision(10) << "{\"seed\": " << c.ensemble.seed << ", \"members\": " << c.ensemble.members
         << ", \"track\": \"" << c.environment.race.track
         << "\", \"tracks\": " << jsonList(trainingTracks(c.environment)) << ", \"minutes\": " << t.spec.plan.minutes
         << ", \"step_budget\": " << t.spec.plan.step_budget << ", \"episodes\": " << state.episode
         << ", \"total_steps\": " << state.total_steps << ", \"wall_time\": " << session.run.elapsed()
         << ",\n\"first_lap\": ";
  if (state.first_pass >= 0) {
    const CheckRecord& first = state.checks[static_cast<size_t>(state.first_pass)];
    result << "{\"episode\": " << first.episode << ", \"total_steps\": " << first.total_steps
           << ", \"wall_time\": " << first.wall_seconds << "}";
    std::printf("wall time to the first lap-completing aggregate: %.1f s\n", first.wall_seconds);
  } else {
    result << "null";
  }
  result << ",\n\"keep_rule\": \"" << keepRuleName(t.spec.plan.keep_rule) << "\"";
  if (state.best >= 0) result << ", \"best_check\": " << state.checks[static_cast<size_t>(state.best)].episode;
  result << ",\n\"lap_checks\": [";
  for (size_t k = 0; k < state.checks.size(); ++k) result << (k ? ",\n  " : "") << checkJson(state.checks[k]);
  return result.str() + "]";
}

// Tables 4-6 for the best lap check's ensemble (the one a run keeps) and the last one (does
// training drift?), as result.json's "last" and "best".
std::string evaluationJson(const ToolRun& t, TrainingSession& session) {
  std::string json = ",\n\"last\": " + driveTables(session.ensemble, t, "last");
  const RunState& state = session.run.state();
  if (state.best < 0) {
    std::printf("no lap check was kept (none lapped %s): no %s\n",
                t.spec.plan.keep_partial ? "a training track" : "every training track", TrainingRun::kBestActors);
    return json + ",\n\"best\": null";
  }
  const std::string best_path = session.run.path(TrainingRun::kBestActors);
  Ensemble best(ensembleConfigFor(inspectCheckpoint(best_path)));
  loadCheckpoint(best_path, best);
  const CheckRecord& kept = state.checks[static_cast<size_t>(state.best)];
  std::printf("\nbest: %s, the lap check after %d episodes (keep rule %s, %.0f steps, %d of %d tracks lapped)\n",
              TrainingRun::kBestActors, kept.episode, keepRuleName(t.spec.plan.keep_rule), kept.result.steps,
              kept.result.environments_passed, kept.result.environments);
  return json + ",\n\"best\": " + driveTables(best, t, "best");
}

int run(int argc, char** argv) {
  const std::vector<std::string> given(argv + 1, argv + argc);
  if (Flags(given, kSwitches).flag("help")) {
    std::cout << kUsage;
    return 0;
  }
  const ToolRun t = parseToolRun(given);
  if (!t.evaluate_only.empty()) return evaluateOnly(t);
  Races races(t.spec);
  // The lap check is the validation: the keep rule picks the lapping ensemble to keep (training
  // goes on and may forget; the last ensemble is saved too).
  const bool members = judgeMembers(t.spec.plan);
  Validator lap_check = [&](Ensemble& e, int failures_allowed) {
    return races.checkLaps(e, members, failures_allowed);
  };
  // Training on several tracks, each episode's track too (a one-track run's curve as it always was).
  const bool several_tracks = races.check_tracks.size() > 1;
  TrainingRun::CurveColumns columns{
      several_tracks ? ",laps,ending,track" : ",laps,ending", [&](const EpisodeRecord& r) {
        const TorcsEnvironment& race = races.of(r);
        return "," + std::to_string(race.laps()) + "," + torcsEpisodeEndName(race.lastEnd()) +
               (several_tracks ? "," + race.track() : "");
      }};
  TrainingSession session(torcsLearner(t.spec.experiment), t.spec.plan, t.place, runSettings(t.spec),
                          races.environments, lap_check, columns);
  const int first_episode = session.run.state().episode;
  if (session.run.resumed()) {
    std::printf("resumed %s after %d episodes (%.1f s of training)\n", t.out().c_str(), first_episode,
                session.run.state().wall_seconds);
  } else {
    saveCommandLine(t.out(), t.args);  // the ports included: a resume without --port uses the same ones
  }
  session.run.run(EpisodePrinter(t, session, races),
                  [&](const CheckRecord& k) { printCheck(session, k, races.check_tracks.size()); });
  printTimeSummary(session, first_episode);
  races.close();
  std::string result = trainingJson(t, session);
  if (t.evaluate) result += evaluationJson(t, session);
  writeTextFile(t.out() + "/result.json", result + "}\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bamddpg::tools::runTool("bamddpg_torcs_experiment", argc, argv, run, kUsage); }
