// The settings a run trained with, as YAML under the keys of config/train_*.yaml, for its run
// directory (settings.yaml): what a run ran with can be read, compared and loaded by a node.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "bamddpg/arm_experiment.h"
#include "bamddpg/torcs_experiment.h"

namespace bamddpg {

// Key-value lines in order; a value is YAML text (a number, a word, a [list]).
using SettingsList = std::vector<std::pair<std::string, std::string>>;

SettingsList torcsSettings(const TorcsExperimentConfig& config);
SettingsList armSettings(const ArmExperimentConfig& config);
// "key: value" lines, after a comment saying what wrote them.
std::string settingsYaml(const SettingsList& settings, const std::string& written_by);

}  // namespace bamddpg
