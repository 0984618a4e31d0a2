// Loads a checkpoint for acting (inference, evaluation), refusing one made for another task.
#pragma once

#include <memory>
#include <string>

#include "bamddpg/learning/ensemble.h"

namespace bamddpg {
namespace nodes {

// The ensemble in `path`, for a task with these state and action sizes (`task` names it in the
// error). One worker thread: acting does not update. Throws CheckpointError.
std::unique_ptr<Ensemble> loadPolicy(const std::string& path, int state_size, int action_size, const std::string& task);

}  // namespace nodes
}  // namespace bamddpg
