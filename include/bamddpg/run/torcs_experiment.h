// Training BAMDDPG on the real TORCS: the settings shared by the in-process tool and the ROS
// trainer, so both learn the same way.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bamddpg/envs/torcs/torcs_environment.h"
#include "bamddpg/learning/train.h"

namespace bamddpg {

struct TorcsExperimentConfig {
  EnsembleConfig ensemble;
  ReplayConfig replay;
  TrainConfig train;
  // Training races (track, laps, action repeat, reward scale, episode limits); the evaluation
  // and driving races derive from it (lapCheckRace, drivingRace).
  TorcsEnvironmentConfig environment;
};

// What no setting holds: the networks' input and output sizes and head, the gated (brake) action,
// the training race's laps. The settings (config/train_torcs.yaml, torcs_policy.yaml; the
// paper's in config/paper.yaml) are read over it by readTorcsExperiment.
TorcsExperimentConfig torcsExperimentShape();

// The lap check during training: one lap of `track` (in a race of the training race's laps), the
// lap ends the episode, eq. 14 unscaled.
// Evaluations end a drive that covers under 2 m in 100 steps, whatever the training's rule.
TorcsEnvironmentConfig lapCheckRace(const TorcsEnvironmentConfig& training, const std::string& track);
TorcsTaskConfig lapCheckTask(const TorcsTaskConfig& training);
// The tracks a training race drives: its rotation, or its one track.
std::vector<std::string> trainingTracks(const TorcsEnvironmentConfig& training);
// Sets the training tracks (one, or several in turn); std::invalid_argument for none.
void setTrainingTracks(TorcsEnvironmentConfig& training, const std::vector<std::string>& tracks);

// The training races of `envs` environments from one: race k on `training`'s port + 2k, its
// spare on the port after it (one environment per member, or one the members take turns on).
// With several training tracks, environment k begins k tracks into the rotation.
std::vector<TorcsEnvironmentConfig> trainingRaces(const TorcsEnvironmentConfig& training, int envs);

// Tables 4-6: a policy drives `steps` control steps without noise, on past its first lap (a race
// of enough laps that it does not end first); eq. 14 unscaled. Leaving the track still ends it.
// With `laps` > 0 the drive ends once it completed that many (a drive measured in laps; `steps`
// is then its time limit).
TorcsEnvironmentConfig drivingRace(const TorcsEnvironmentConfig& training, const std::string& track, int steps,
                                   int laps = 0);
TorcsTaskConfig drivingTask(const TorcsTaskConfig& training, int steps, int laps = 0);
constexpr int kPaperDrivingSteps = 5000;

// The paper's training track and its two generalisation tracks (CG1, CG2).
std::vector<std::string> paperTracks();
// Every track of `category` under the TORCS track directory, as category/name, sorted.
std::vector<std::string> installedTracks(const std::string& category, const std::string& track_dir = kTorcsTrackDir);
// The tracks of `paper`, `road` (every road track installed) and category/name items, each of
// `lists` one item or several comma-separated (a flag's value). Throws std::invalid_argument
// naming a track that is not installed.
std::vector<std::string> expandTracks(const std::vector<std::string>& lists,
                                      const std::string& track_dir = kTorcsTrackDir);

// A TORCS car as an evaluation sees it: the environment to drive and the task that judges it
// (laps, lap times, why the episode ended).
struct TorcsCar {
  Environment& environment;
  const TorcsTask& task;
};

// One policy's drive on one track: a row of Tables 4-6.
struct DriveResult {
  std::string track;
  std::string policy;  // "subpolicy 1".."subpolicy N", "aggregated"
  int steps = 0;
  int laps = 0;
  double total_reward = 0.0;    // eq. 14, unscaled
  double first_lap_time = 0.0;  // s of simulated time, 0 without a lap
  double best_lap_time = 0.0;   // the fastest completed lap, 0 without one
  TorcsEpisodeEnd end = TorcsEpisodeEnd::kRunning;
  // m along the track (distFromStart) where the drive ended: where a car left the track, which
  // turn a policy loses, is there to read.
  double end_distance = 0.0;
  // The paper's "pass": at least one lap without leaving the track (leaving it ends the drive).
  bool pass() const { return laps >= 1; }
};

// Every subpolicy and then the aggregate drive one episode on each track, in the car
// `car_on(track)` returns for that track (valid until its next call).
std::vector<DriveResult> evaluateDrives(Ensemble& ensemble, const std::vector<std::string>& tracks,
                                        const std::function<TorcsCar(const std::string&)>& car_on);

// Tables 4-6 as Markdown and as JSON (a list of rows).
std::string driveTableMarkdown(const std::vector<DriveResult>& results);
std::string driveTableJson(const std::vector<DriveResult>& results);
// Writes both into `dir` (table4.md, table4.json) when it is not empty; returns the Markdown.
std::string writeDriveTables(const std::vector<DriveResult>& results, const std::string& dir);

}  // namespace bamddpg
