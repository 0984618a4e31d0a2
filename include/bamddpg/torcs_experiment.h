// Training BAMDDPG on the real TORCS: the settings shared by the in-process tool and the ROS
// trainer, so both learn the same way.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bamddpg/envs/torcs_environment.h"
#include "bamddpg/train.h"

namespace bamddpg {

struct TorcsExperimentConfig {
  EnsembleConfig ensemble;
  ReplayConfig replay;
  TrainConfig train;
  // Training races (track, laps, action repeat, reward scale, episode limits); the evaluation
  // races derive from it with evaluationRaces().
  TorcsEnvironmentConfig environment;
};

// The settings this package uses for TORCS (the README lists them and how they were chosen).
// race_script and driver_dir are left empty: they depend on the installation.
TorcsExperimentConfig defaultTorcsExperiment();

// The evaluation race for `track` from the training one: one lap, the lap ends the episode, and
// the reward is eq. 14 unscaled (Tables 4 and 6 report it).
TorcsEnvironmentConfig evaluationRace(const TorcsEnvironmentConfig& training, const std::string& track);
// The same for the task alone (the ROS trainer's races are the bridge's business).
TorcsTaskConfig evaluationTask(const TorcsTaskConfig& training);

// The paper's training track and its two generalisation tracks (CG1, CG2).
std::vector<std::string> paperTracks();

// One policy's lap on one track: a row of Tables 4 and 6.
struct LapResult {
  std::string track;
  PolicyScore score;  // one episode: steps, eq. 14 total, successes = lap completed
};

// Every subpolicy and the aggregate drive one episode (a lap, or the step limit) on each track,
// in the environment `race_on(track)` returns for that track (valid until its next call).
std::vector<LapResult> evaluateLaps(Ensemble& ensemble, const std::vector<std::string>& tracks,
                                    const std::function<Environment&(const std::string&)>& race_on);

// Tables 4 / 6 as Markdown (track, policy, steps, total reward, lap completed) and as JSON.
std::string lapTableMarkdown(const std::vector<LapResult>& results);
std::string lapTableJson(const std::vector<LapResult>& results);
// Writes both into `dir` (table4.md, table4.json) when it is not empty; returns the Markdown.
std::string writeLapTables(const std::vector<LapResult>& results, const std::string& dir);

}  // namespace bamddpg
