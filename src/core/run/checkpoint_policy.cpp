#include "bamddpg/run/checkpoint_policy.h"

#include <memory>

#include "bamddpg/run/run_settings.h"

namespace bamddpg {

namespace {

// The fields readTorcsPolicy reads, from `policy` into `task`.
void setPolicy(const TorcsTaskConfig& policy, TorcsTaskConfig& task) {
  task.action_repeat = policy.action_repeat;
  task.pedals = policy.pedals;
  task.gearbox = policy.gearbox;
  task.observe_previous_action = policy.observe_previous_action;
  task.track_angles = policy.track_angles;
}

std::vector<std::string> differences(const SettingsList& stored, const SettingsList& configured) {
  std::vector<std::string> lines;
  for (const SettingChange& change : settingChanges(stored, configured)) {
    if (change.other) lines.push_back(change.key + ": " + change.value + " (configured: " + *change.other + ")");
  }
  return lines;
}

}  // namespace

DrivingPolicy drivingPolicy(const std::string& path, const CheckpointInfo& info, const TorcsTaskConfig& configured) {
  DrivingPolicy result;
  result.task = configured;
  result.stored = !info.policy.empty();
  if (result.stored) {
    const auto text = std::make_shared<TextSettings>(textSettings(info.policy, "checkpoint " + path));
    setPolicy(readTorcsPolicy(SettingsReader(text)), result.task);
    result.overridden = differences(info.policy, torcsPolicySettings(configured));
  }
  if (result.task.stateSize() != info.state_size || info.action_size != kTorcsActionSize) {
    throw CheckpointError("checkpoint " + path + " was trained for state " + std::to_string(info.state_size) +
                          " / action " + std::to_string(info.action_size) + ", but the TORCS task with the " +
                          (result.stored ? "stored" : "configured") + " policy has state " +
                          std::to_string(result.task.stateSize()) + " / action " + std::to_string(kTorcsActionSize) +
                          " (observe_previous_action " + (result.task.observe_previous_action ? "true" : "false") +
                          ")");
  }
  return result;
}

std::string describeDrivingPolicy(const std::string& path, const DrivingPolicy& policy) {
  if (!policy.stored) return path + " stores no policy: it drives with the configured gearbox, pedals and observation";
  std::string line = path + " drives with the policy it stores";
  if (policy.overridden.empty()) return line + " (the configured one)";
  line += ", where the configured one differs: ";
  for (size_t i = 0; i < policy.overridden.size(); ++i) line += (i > 0 ? "; " : "") + policy.overridden[i];
  return line;
}

}  // namespace bamddpg
