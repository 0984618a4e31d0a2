// The learning settings every task shares (ensemble, members' networks and optimisers, replay,
// training length and noise schedule), read from ~ parameters; the tasks add their own.
#pragma once

#include "bamddpg/train.h"
#include "param_reader.h"

namespace bamddpg {
namespace nodes {

// Overwrites the shared fields of `ensemble`, `replay` and `train`; leaves train.noise alone.
void readLearning(const ParamReader& params, EnsembleConfig& ensemble, ReplayConfig& replay, TrainConfig& train);

}  // namespace nodes
}  // namespace bamddpg
