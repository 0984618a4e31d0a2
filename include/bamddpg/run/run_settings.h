// A run's settings both ways, under the keys of config/train_*.yaml: read into the configs (the
// nodes from ROS parameters, the tools from the YAML files and flags: one reader for both), and
// written from them into a run directory's settings.yaml, which a resumed run reads back.
#pragma once

#include <string>
#include <vector>

#include "bamddpg/run/arm_experiment.h"
#include "bamddpg/run/torcs_experiment.h"
#include "bamddpg/util/settings.h"

namespace bamddpg {

// Overwrites the fields of `ensemble`, `replay` and `train` every task shares (train.noise is the
// task's).
void readLearning(const SettingsReader& settings, EnsembleConfig& ensemble, ReplayConfig& replay, TrainConfig& train);
// The ensemble, replay, training and task settings of TORCS; the races are the caller's.
TorcsExperimentConfig readTorcsExperiment(const SettingsReader& settings);
// The task's settings alone (what evaluating needs).
TorcsTaskConfig readTorcsTask(const SettingsReader& settings);
// How a policy acts (config/torcs_policy.yaml: what driving needs): the action repeat, the pedals,
// the gearbox and the observation; the task's other fields stay the defaults.
TorcsTaskConfig readTorcsPolicy(const SettingsReader& settings);
Gearbox readGearbox(const SettingsReader& settings);  // gear_upshift_kmh, gear_downshift_margin_kmh
ArmExperimentConfig readArmExperiment(const SettingsReader& settings);

SettingsList torcsSettings(const TorcsExperimentConfig& config);
// readTorcsPolicy's keys alone: what every actors file of a TORCS run stores (checkpoint_policy.h).
SettingsList torcsPolicySettings(const TorcsTaskConfig& task);
SettingsList armSettings(const ArmExperimentConfig& config);
// "key: value" lines, after a comment saying what wrote them.
std::string settingsYaml(const SettingsList& settings, const std::string& written_by);
// The same as settings to read (each value's origin `origin`).
TextSettings textSettings(const SettingsList& settings, const std::string& origin);

}  // namespace bamddpg
