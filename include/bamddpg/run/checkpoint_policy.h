// The policy a TORCS actors file drives with. Every actors file a TORCS run writes stores its
// policy settings (the action repeat, the pedals, the gearbox, the observation: readTorcsPolicy's
// keys), so that a driver needs the file alone; an older file stores none and drives with the
// settings it is given, as before.
#pragma once

#include <string>
#include <vector>

#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/learning/checkpoint.h"

namespace bamddpg {

struct DrivingPolicy {
  TorcsTaskConfig task;  // `configured` with the stored policy's fields
  bool stored = false;   // the policy is the file's, not `configured`'s
  // The keys where the stored policy differs from `configured`, as "key: stored (configured: other)".
  std::vector<std::string> overridden;
};

// The task `configured` (read from a node's parameters or a tool's settings) driving the actors of
// `path`, whose header is `info`. Throws SettingsError naming the file when its stored policy does
// not read, CheckpointError when the file's actors do not take the observation the policy makes.
DrivingPolicy drivingPolicy(const std::string& path, const CheckpointInfo& info, const TorcsTaskConfig& configured);

// One line saying which policy drives `path` and what the stored one overrides.
std::string describeDrivingPolicy(const std::string& path, const DrivingPolicy& policy);

}  // namespace bamddpg
