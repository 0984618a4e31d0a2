// Loads a checkpoint for acting (inference, evaluation), refusing one made for another task.
#pragma once

#include <memory>
#include <string>

#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/learning/ensemble.h"

namespace bamddpg {
namespace nodes {

// The ensemble in `path`, for a task with these state and action sizes (`task` names it in the
// error). One worker thread: acting does not update. Throws CheckpointError.
std::unique_ptr<Ensemble> loadPolicy(const std::string& path, int state_size, int action_size, const std::string& task);

// `configured` (the node's parameters) driving the actors of `path`: with the policy the file
// stores, if it stores one (checkpoint_policy.h). Logs which it is and each parameter the file's
// policy overrides. Throws CheckpointError and SettingsError.
TorcsTaskConfig torcsDrivingTask(const std::string& path, const TorcsTaskConfig& configured, const std::string& node);

}  // namespace nodes
}  // namespace bamddpg
