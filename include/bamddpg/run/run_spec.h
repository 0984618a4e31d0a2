// A training run's settings, all of them: what it learns (run_settings.h) and how the run goes
// (environments, checks, what it keeps, its budget, its evaluation). Read once through one
// SettingsReader (config/*.yaml and flags in the tools, ROS parameters in trainer_node), validated
// once, and written once into the run directory's settings.yaml (training_session.h).
#pragma once

#include <string>
#include <vector>

#include "bamddpg/run/arm_experiment.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/torcs_experiment.h"
#include "bamddpg/run/training_run.h"

namespace bamddpg {

// How a run is cut into chunks, what it keeps and its budgets (keys envs, check_every, keep_rule,
// keep_partial, minutes, step_budget).
struct RunPlan {
  int envs = 1;         // 1: the members take turns on one environment; N = members: member k drives env k
  int check_every = 0;  // episodes per chunk: then a validation and a checkpoint (0: one chunk)
  KeepRule keep_rule = KeepRule::kLatest;
  bool keep_partial = false;  // TrainingRunConfig's
  double minutes = 0.0;       // wall-time budget over all resumes (0: none)
  long step_budget = 0;       // environment steps over all resumes (0: none)
};

struct TorcsRunSpec {
  TorcsExperimentConfig experiment;  // environment.race.track: the training track (key track)
  RunPlan plan;
  // The Tables 4-6 drives after training (empty: none): category/name, paper or road items
  // (expandTracks), expanded where they are driven, as the trainer may not have TORCS's tracks.
  std::vector<std::string> eval_tracks;
  int eval_steps = 0;  // each drive's steps, or its time limit with eval_laps
  int eval_laps = 0;   // > 0: a drive ends after this many laps
};

struct ArmRunSpec {
  ArmExperimentConfig experiment;
  RunPlan plan;
  int check_episodes = 0;  // validation episodes per check
};

// Throw SettingsError naming the key and where it came from.
TorcsRunSpec readTorcsRunSpec(const SettingsReader& settings);
ArmRunSpec readArmRunSpec(const SettingsReader& settings);

// The keys of config/train_torcs.yaml and train_arm.yaml that only trainer_node reads (how it
// finds its environments and starts); the readers above read all the others.
const std::vector<std::string>& torcsNodeOnlyKeys();
const std::vector<std::string>& armNodeOnlyKeys();

// The lines of the run's settings.yaml; read back by the readers above, they give the same spec.
SettingsList runSettings(const TorcsRunSpec& spec);
SettingsList runSettings(const ArmRunSpec& spec);

}  // namespace bamddpg
