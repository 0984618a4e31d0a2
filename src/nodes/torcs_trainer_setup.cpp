#include "torcs_trainer_setup.h"

#include "hosted_bridges.h"
#include "ros_torcs_environment.h"
#include "trainer.h"

namespace bamddpg {
namespace nodes {

std::string evaluateTorcsDrives(Ensemble& ensemble, ros::NodeHandle& nh, const TorcsTaskConfig& task,
                                const std::vector<std::string>& tracks, double step_timeout_s,
                                const std::string& output_dir, int steps, int laps) {
  RosTorcsEnvironment env(nh, "env0", drivingTask(task, steps, laps), step_timeout_s, 60.0);
  const std::vector<DriveResult> drives = evaluateDrives(ensemble, tracks, [&env](const std::string& track) {
    env.setTrack(track);
    return TorcsCar{env, env.task()};
  });
  for (const DriveResult& r : drives) {
    ROS_INFO("evaluation: %s, %s: %d steps, %d laps (first %.2f s, best %.2f s), eq. 14 total %.1f, %s",
             r.track.c_str(), r.policy.c_str(), r.steps, r.laps, r.first_lap_time, r.best_lap_time, r.total_reward,
             r.pass() ? "pass" : "no pass");
  }
  return writeDriveTables(drives, output_dir);
}

namespace {

// The trainer may run where TORCS's tracks are not installed (remote environments): only the
// `paper` item is expanded here, explicit tracks are the bridges' to find.
std::vector<std::string> namedTracks(const std::vector<std::string>& items) {
  std::vector<std::string> tracks;
  for (const std::string& item : items) {
    if (item == "road") throw ParamError("parameter eval_tracks: road is for the tools; list the tracks");
    const std::vector<std::string> these = item == "paper" ? paperTracks() : std::vector<std::string>{item};
    tracks.insert(tracks.end(), these.begin(), these.end());
  }
  return tracks;
}

}  // namespace

TrainerSetup torcsTrainerSetup(const ParamReader& params, ros::NodeHandle& nh, const EnvironmentParams& envs) {
  if (envs.publish_transitions) throw ParamError("parameter publish_transitions: not available for TORCS");
  const TorcsRunSpec spec = readTorcsRunSpec(params);
  const TorcsExperimentConfig& c = spec.experiment;
  TrainerSetup setup;
  if (params.get<bool>("bridges_in_trainer")) setup.hosted = std::make_shared<HostedBridges>(nh, spec.plan.envs);
  setup.learner = torcsLearner(c);
  setup.plan = spec.plan;
  setup.settings = runSettings(spec);
  // As bamddpg_torcs_experiment's races: on several tracks, environment k begins k tracks in.
  const std::vector<TorcsEnvironmentConfig> races = trainingRaces(c.environment, spec.plan.envs);
  for (int k = 0; k < spec.plan.envs; ++k) {
    auto env = std::make_unique<RosTorcsEnvironment>(nh, "env" + std::to_string(k), c.environment.task,
                                                     envs.step_timeout_s, 60.0);
    env->rotateTracks(races[static_cast<size_t>(k)].track_rotation);
    setup.environments.push_back(std::move(env));
  }
  // The lap check races on env0 between chunks, when no training episode is running; races are
  // told apart by number, so the training environment there ignores its packets. On several
  // tracks it drives a lap of each; on one, the bridge's track.
  auto lap =
      std::make_shared<RosTorcsEnvironment>(nh, "env0", lapCheckTask(c.environment.task), envs.step_timeout_s, 60.0);
  const std::vector<std::string> check_tracks = c.environment.track_rotation;
  setup.validate = [lap, check_tracks](Ensemble& ensemble, bool members, int failures_allowed) {
    if (check_tracks.empty()) return validateBySuccess(ensemble, *lap, 1, 1, members);
    return validateOnTracks(ensemble, *lap, check_tracks, members, failures_allowed);
  };
  setup.checks_file = "lap_checks.csv";
  const std::vector<std::string> tracks = namedTracks(spec.eval_tracks);
  if (!tracks.empty()) {
    const TorcsTaskConfig task = c.environment.task;
    const double timeout = envs.step_timeout_s;
    const int steps = spec.eval_steps, laps = spec.eval_laps;
    setup.evaluate = [nh, task, tracks, timeout, steps, laps](Ensemble& ensemble, const std::string& dir) mutable {
      return "Tables 4-6 (" + std::to_string(steps) + " steps, no noise):\n" +
             evaluateTorcsDrives(ensemble, nh, task, tracks, timeout, dir, steps, laps);
    };
  }
  return setup;
}

}  // namespace nodes
}  // namespace bamddpg
