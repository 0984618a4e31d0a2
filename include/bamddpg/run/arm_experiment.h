// Training and evaluating BAMDDPG on the 2D arm in one process: the settings and the run.
// Shared by the command-line tool and the learning test so both train the same way.
#pragma once

#include <string>

#include "bamddpg/envs/arm/arm_task.h"
#include "bamddpg/learning/train.h"

namespace bamddpg {

struct ArmExperimentConfig {
  EnsembleConfig ensemble;
  ReplayConfig replay;
  TrainConfig train;
  ArmTaskConfig task;
  int eval_episodes = 100;  // our Table 1; the tool also writes the paper's 20 (table1_20.*)
  uint64_t eval_seed = 12345;
};

// The settings this package uses for the arm (docs/design.md lists them and how they were chosen).
ArmExperimentConfig defaultArmExperiment();

}  // namespace bamddpg
