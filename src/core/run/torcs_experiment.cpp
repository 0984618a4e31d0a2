#include "bamddpg/run/torcs_experiment.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <system_error>

#include "bamddpg/util/text_file.h"

namespace bamddpg {

TorcsExperimentConfig torcsExperimentShape() {
  TorcsExperimentConfig c;
  DdpgConfig& m = c.ensemble.member;
  m.state_size = kTorcsStateSize;
  m.action_size = kTorcsActionSize;
  m.actor_output = Activation::kTanh;
  // brake_keep_probability gates the brake (steer, throttle, brake), and brake pulses hold it.
  c.train.gated_dimension = 2;
  c.environment.race.laps = 10;  // the step limit ends a training episode, not the race
  return c;
}

namespace {
// Evaluations judge standing still by one rule whatever the training used (8 s to cover 2 m), so
// that configurations with other training rules are compared on the same drives.
TorcsTaskConfig judgedAsEvaluation(const TorcsTaskConfig& training) {
  TorcsTaskConfig t = training;
  t.reward.kind = TorcsRewardKind::kEq14;  // drives are compared by eq. 14 and lap times, whatever was learnt
  t.reward_scale = 1.0;
  t.episode.no_progress_steps = 100;
  t.episode.min_progress = 2.0;
  return t;
}
}  // namespace

TorcsTaskConfig lapCheckTask(const TorcsTaskConfig& training) {
  TorcsTaskConfig t = judgedAsEvaluation(training);
  t.episode.lap_limit = 1;
  return t;
}

TorcsEnvironmentConfig lapCheckRace(const TorcsEnvironmentConfig& training, const std::string& track) {
  TorcsEnvironmentConfig e = training;
  e.race.track = track;
  e.track_rotation.clear();
  // The race keeps the training race's laps, as over ROS, where the check drives in the training
  // bridge's race: a one-lap race ends on the line and gives the check's last step another reward.
  e.task = lapCheckTask(training.task);
  return e;
}

std::vector<std::string> trainingTracks(const TorcsEnvironmentConfig& training) {
  if (training.track_rotation.empty()) return {training.race.track};
  return training.track_rotation;
}

void setTrainingTracks(TorcsEnvironmentConfig& training, const std::vector<std::string>& tracks) {
  if (tracks.empty()) throw std::invalid_argument("training tracks: none given");
  training.race.track = tracks.front();
  training.track_rotation = tracks.size() > 1 ? tracks : std::vector<std::string>{};
}

std::vector<TorcsEnvironmentConfig> trainingRaces(const TorcsEnvironmentConfig& training, int envs) {
  std::vector<TorcsEnvironmentConfig> races;
  for (int k = 0; k < envs; ++k) {
    TorcsEnvironmentConfig e = training;
    e.race.port = training.race.port + 2 * k;
    e.spare_port = e.race.port + 1;
    // Environment k begins k tracks into the rotation, so that the environments drive different
    // tracks at any time.
    if (!e.track_rotation.empty()) {
      const size_t shift = static_cast<size_t>(k) % e.track_rotation.size();
      std::rotate(e.track_rotation.begin(), e.track_rotation.begin() + static_cast<long>(shift),
                  e.track_rotation.end());
      e.race.track = e.track_rotation.front();
    }
    races.push_back(e);
  }
  return races;
}

TorcsTaskConfig drivingTask(const TorcsTaskConfig& training, int steps, int laps) {
  TorcsTaskConfig t = judgedAsEvaluation(training);
  t.episode.lap_limit = laps;
  t.episode.max_steps = steps;
  return t;
}

TorcsEnvironmentConfig drivingRace(const TorcsEnvironmentConfig& training, const std::string& track, int steps,
                                   int laps) {
  TorcsEnvironmentConfig e = training;
  e.race.track = track;
  e.track_rotation.clear();
  // A lap takes well over 300 ticks on every road track: the race outlasts the drive. One lap
  // more than a drive in laps needs, so the race is still on when the last one completes.
  e.race.laps = std::max({1, steps * training.task.action_repeat / 300, laps + 1});
  e.task = drivingTask(training.task, steps, laps);
  return e;
}

std::vector<std::string> paperTracks() { return {"road/aalborg", "road/g-track-1", "road/g-track-2"}; }

std::vector<std::string> installedTracks(const std::string& category, const std::string& track_dir) {
  std::vector<std::string> tracks;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(track_dir + "/" + category, error)) {
    const std::string track = category + "/" + entry.path().filename().string();
    if (torcsTrackInstalled(track, track_dir)) tracks.push_back(track);
  }
  std::sort(tracks.begin(), tracks.end());
  return tracks;
}

std::vector<std::string> expandTracks(const std::vector<std::string>& lists, const std::string& track_dir) {
  std::vector<std::string> tracks;
  const auto add = [&](const std::string& item) {
    std::vector<std::string> these{item};
    if (item == "paper") these = paperTracks();
    if (item == "road") these = installedTracks("road", track_dir);
    if (these.empty()) throw std::invalid_argument("no road tracks under " + track_dir);
    for (const std::string& track : these) {
      if (!torcsTrackInstalled(track, track_dir)) {
        throw std::invalid_argument("track '" + track + "' is not installed under " + track_dir);
      }
      if (std::find(tracks.begin(), tracks.end(), track) == tracks.end()) tracks.push_back(track);
    }
  };
  for (const std::string& list : lists) {
    std::stringstream items(list);
    for (std::string item; std::getline(items, item, ',');) add(item);
  }
  if (tracks.empty()) throw std::invalid_argument("an empty list of tracks");
  return tracks;
}

namespace {

// One episode of evaluatePolicy, then what the task saw of it (laps, lap time, how it ended).
DriveResult drive(Ensemble& ensemble, int policy, const std::string& track, TorcsCar car) {
  const PolicyScore score = evaluatePolicy(ensemble, car.environment, policy, 1, 1);
  DriveResult r;
  r.track = track;
  r.policy = score.name;
  r.steps = static_cast<int>(score.average_steps);
  r.total_reward = score.total_reward;
  r.laps = car.task.laps();
  r.first_lap_time = car.task.firstLapTime();
  r.best_lap_time = car.task.bestLapTime();
  r.end = car.task.end();
  r.end_distance = car.task.sensors().dist_from_start;
  return r;
}

}  // namespace

std::vector<DriveResult> evaluateDrives(Ensemble& ensemble, const std::vector<std::string>& tracks,
                                        const std::function<TorcsCar(const std::string&)>& car_on) {
  std::vector<DriveResult> results;
  for (const std::string& track : tracks) {
    const TorcsCar car = car_on(track);
    for (int p = 0; p <= ensemble.size(); ++p) results.push_back(drive(ensemble, p, track, car));
  }
  return results;
}

std::string writeDriveTables(const std::vector<DriveResult>& results, const std::string& dir) {
  const std::string table = driveTableMarkdown(results);
  if (!dir.empty()) {
    writeTextFile(dir + "/table4.md", table);
    writeTextFile(dir + "/table4.json", driveTableJson(results));
  }
  return table;
}

std::string driveTableMarkdown(const std::vector<DriveResult>& results) {
  std::ostringstream out;
  out << std::fixed;
  out << "| track | policy | steps | laps | total reward | first lap (s) | best lap (s) | "
         "ended | ended at (m) | pass |\n"
         "| --- | --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | --- |\n";
  for (const DriveResult& r : results) {
    out << "| " << r.track << " | " << r.policy << " | " << r.steps << " | " << r.laps << " | " << std::setprecision(1)
        << r.total_reward << " | ";
    if (r.laps > 0) {
      out << std::setprecision(2) << r.first_lap_time << " | " << r.best_lap_time;
    } else {
      out << "- | -";
    }
    out << " | " << torcsEpisodeEndName(r.end) << " | " << std::setprecision(0) << r.end_distance << " | "
        << (r.pass() ? "yes" : "no") << " |\n";
  }
  return out.str();
}

std::string driveTableJson(const std::vector<DriveResult>& results) {
  std::ostringstream out;
  out << std::setprecision(10) << "[";
  for (size_t i = 0; i < results.size(); ++i) {
    const DriveResult& r = results[i];
    out << (i ? ",\n " : "") << "{\"track\": \"" << r.track << "\", \"policy\": \"" << r.policy
        << "\", \"steps\": " << r.steps << ", \"laps\": " << r.laps << ", \"total_reward\": " << r.total_reward
        << ", \"first_lap_time\": " << r.first_lap_time << ", \"best_lap_time\": " << r.best_lap_time
        << ", \"ended\": \"" << torcsEpisodeEndName(r.end) << "\", \"end_distance\": " << r.end_distance
        << ", \"pass\": " << (r.pass() ? "true" : "false") << "}";
  }
  out << "]\n";
  return out.str();
}

}  // namespace bamddpg
