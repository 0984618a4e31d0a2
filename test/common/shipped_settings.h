// The settings config/*.yaml ship, read as the tools read them: the only place of their defaults,
// so a test that wants "the defaults" reads them here rather than keeping a copy in C++.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "../../src/tools/yaml_settings.h"
#include "bamddpg/run/run_spec.h"

namespace bamddpg {
namespace testing_support {

// The files of config/ (later ones over earlier ones).
inline std::shared_ptr<TextSettings> shippedSettings(const std::vector<std::string>& files) {
  auto settings = std::make_shared<TextSettings>();
  for (const std::string& f : files) tools::loadYamlFile(tools::configDirectory() + "/" + f, *settings);
  return settings;
}

inline TorcsRunSpec shippedTorcsRun(const std::string& overlay = "") {
  std::vector<std::string> files{"train_torcs.yaml", "torcs_policy.yaml"};
  if (!overlay.empty()) files.push_back(overlay);
  return readTorcsRunSpec(SettingsReader(shippedSettings(files)));
}

// bamddpg_torcs_experiment's configuration (overlay: paper.yaml, racing.yaml, or none).
inline TorcsExperimentConfig shippedTorcsExperiment(const std::string& overlay = "") {
  return shippedTorcsRun(overlay).experiment;
}

inline ArmExperimentConfig shippedArmExperiment() {
  return readArmExperiment(SettingsReader(shippedSettings({"train_arm.yaml"})));
}

}  // namespace testing_support
}  // namespace bamddpg
