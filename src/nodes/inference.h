// inference_node: a trained ensemble as a controller. Every observation is answered with the
// aggregated command (mean of the members' actions) and the members' spread.
#pragma once

#include <ros/ros.h>

#include <memory>

#include "answer_diagnostics.h"
#include "bamddpg/ArmObservation.h"
#include "bamddpg/learning/ensemble.h"

namespace bamddpg {
namespace nodes {

class InferenceNode {
 public:
  // Throws CheckpointError / ParamError when the checkpoint is missing, damaged or does not fit.
  InferenceNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

 private:
  void onObservation(const ArmObservation::ConstPtr& observation);

  std::unique_ptr<Ensemble> ensemble_;
  ros::Publisher command_pub_, spread_pub_;
  ros::Subscriber observation_sub_;
  Vector mean_, spread_;
  uint64_t rejected_ = 0;
  std::unique_ptr<AnswerDiagnostics> diagnostics_;
};

}  // namespace nodes
}  // namespace bamddpg
