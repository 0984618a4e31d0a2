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
  int eval_episodes = 0;  // our Table 1; the tool also writes the paper's 20 (table1_20.*)
  uint64_t eval_seed = 0;
};

// What no setting holds: the networks' input and output sizes and head. The settings
// (config/train_arm.yaml) are read over it by readArmExperiment.
ArmExperimentConfig armExperimentShape();

}  // namespace bamddpg
