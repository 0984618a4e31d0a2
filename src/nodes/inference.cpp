#include "inference.h"

#include <cmath>

#include "bamddpg/ActionSpread.h"
#include "bamddpg/ArmCommand.h"
#include "bamddpg/envs/arm/arm_task.h"
#include "param_reader.h"
#include "policy_loader.h"

namespace bamddpg {
namespace nodes {

InferenceNode::InferenceNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const ParamReader params(private_nh);
  const std::string path = params.get<std::string>("checkpoint");
  ensemble_ = loadPolicy(path, ArmTask::kStateSize, ArmTask::kActionSize, "the arm");
  mean_ = Vector::Zero(ensemble_->actionSize());
  spread_ = Vector::Zero(ensemble_->actionSize());
  command_pub_ = nh.advertise<ArmCommand>("command", 10);
  spread_pub_ = nh.advertise<ActionSpread>("spread", 10);
  diagnostics_ = std::make_unique<AnswerDiagnostics>(private_nh, "Inference", "observations");
  observation_sub_ =
      nh.subscribe("observation", 10, &InferenceNode::onObservation, this, ros::TransportHints().tcpNoDelay());
  ROS_INFO("inference: %d members from %s", ensemble_->size(), path.c_str());
}

void InferenceNode::onObservation(const ArmObservation::ConstPtr& observation) {
  const ros::WallTime arrived = ros::WallTime::now();
  bool finite = observation->state.size() == static_cast<size_t>(ensemble_->stateSize());
  for (float v : observation->state) finite = finite && std::isfinite(v);
  if (!finite) {
    ++rejected_;
    diagnostics_->refused();
    ROS_ERROR_THROTTLE(1.0, "inference: ignored %lu observations with a wrong size or NaN (expected %d values)",
                       static_cast<unsigned long>(rejected_), ensemble_->stateSize());
    return;
  }
  if (observation->done) return;  // nothing to answer until the next episode starts
  ensemble_->aggregateAct(observation->state.data(), mean_.data(), spread_.data());

  ArmCommand command;
  command.header.stamp = observation->header.stamp;
  command.step = observation->step;
  command.action.assign(mean_.data(), mean_.data() + mean_.size());
  command_pub_.publish(command);
  diagnostics_->answered((ros::WallTime::now() - arrived).toSec());

  if (spread_pub_.getNumSubscribers() > 0) {
    ActionSpread spread;
    spread.header = command.header;
    spread.mean = command.action;
    spread.std.assign(spread_.data(), spread_.data() + spread_.size());
    const Matrix& members = ensemble_->memberActions();
    spread.members.assign(members.data(), members.data() + members.size());
    spread_pub_.publish(spread);
  }
}

}  // namespace nodes
}  // namespace bamddpg
