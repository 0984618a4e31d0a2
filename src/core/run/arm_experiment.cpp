#include "bamddpg/run/arm_experiment.h"

namespace bamddpg {

ArmExperimentConfig armExperimentShape() {
  ArmExperimentConfig c;
  c.ensemble.member.state_size = ArmTask::kStateSize;
  c.ensemble.member.action_size = ArmTask::kActionSize;
  c.ensemble.member.actor_output = Activation::kTanh;
  return c;
}

}  // namespace bamddpg
