// The learning settings shared by trainer_node and evaluator_node, read from ~ parameters.
#pragma once

#include "bamddpg/arm_experiment.h"
#include "param_reader.h"

namespace bamddpg {
namespace nodes {

// Fills every field of an ArmExperimentConfig from the private parameters (config/train_arm.yaml).
ArmExperimentConfig readArmExperiment(const ParamReader& params);

}  // namespace nodes
}  // namespace bamddpg
