#include "arm_sim.h"

#include <geometry_msgs/TransformStamped.h>
#include <rosgraph_msgs/Clock.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "param_reader.h"

namespace bamddpg {
namespace nodes {

namespace {

geometry_msgs::TransformStamped planarTransform(const ros::Time& stamp, const std::string& parent,
                                                const std::string& child, double x, double y, double yaw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = y;
  t.transform.rotation.z = std::sin(yaw / 2.0);
  t.transform.rotation.w = std::cos(yaw / 2.0);
  return t;
}

}  // namespace

ArmSimNode::ArmSimNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) : nh_(nh) {
  const ParamReader params(private_nh);
  ArmTaskConfig config;
  config.dt = params.positive("dt");
  config.goal_radius = params.positive("goal_radius");
  config.hold_steps = params.nonNegativeInt("hold_steps");
  config.max_steps = params.positiveInt("max_steps");
  real_time_ = params.get<bool>("real_time");
  publish_link_tf_ = params.get<bool>("publish_link_tf");
  const bool clock_wanted = params.get<bool>("publish_clock");
  frame_prefix_ = params.get<std::string>("frame_prefix");
  const uint64_t first_seed = static_cast<uint64_t>(params.nonNegativeInt("first_seed"));

  std::string description;
  if (!nh.getParam("robot_description", description)) {
    throw ParamError("parameter " + nh.resolveName("robot_description") + " (the arm's URDF) is missing");
  }
  task_ = std::make_unique<ArmTask>(armGeometryFromUrdf(description), config);
  dt_ = ros::Duration(config.dt);
  publish_clock_ = clock_wanted && !real_time_ && ros::Time::isSimTime();
  sim_time_ = ros::Time(1.0);  // time zero means "no time yet" in ROS

  joint_state_.name = {task_->geometry().shoulder.name, task_->geometry().elbow.name};
  joint_state_.position.assign(2, 0.0);
  joint_state_.velocity.assign(2, 0.0);

  observation_pub_ = nh.advertise<ArmObservation>("observation", 10, true);
  joint_state_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  if (publish_clock_) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  diagnostics_ = std::make_unique<AnswerDiagnostics>(private_nh, "Simulator", "commands");
  command_sub_ = nh.subscribe("command", 10, &ArmSimNode::onCommand, this, ros::TransportHints().tcpNoDelay());
  reset_srv_ = nh.advertiseService("reset", &ArmSimNode::onReset, this);

  startEpisode(first_seed);
  if (real_time_) {
    real_time_timer_ = nh.createWallTimer(ros::WallDuration(config.dt), &ArmSimNode::onRealTimeTick, this);
  }
  if (publish_clock_) {
    // Between steps sim time stands still; repeating it lets late subscribers (rosbag record,
    // rostopic) see a valid time instead of waiting for the next step.
    clock_timer_ = nh.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) { publishClock(); });
  }
  ROS_INFO("arm_sim: links %.3f m and %.3f m from the URDF, %s mode, dt %.3f s%s", task_->geometry().link1_length,
           task_->geometry().link2_length, real_time_ ? "real-time" : "lockstep", config.dt,
           publish_clock_ ? ", publishing /clock" : "");
}

void ArmSimNode::startEpisode(uint64_t seed) {
  observation_.state.resize(ArmTask::kStateSize);
  task_->reset(seed, observation_.state.data());
  ++episode_;
  observation_.reward = 0.0f;
  observation_.done = observation_.terminal = observation_.success = false;
  observation_.episode = episode_;
  observation_.step = 0;
  held_action_[0] = held_action_[1] = 0.0f;
  publish();
}

void ArmSimNode::stepWith(const float* action) {
  const StepResult result = task_->step(action, observation_.state.data());
  observation_.reward = result.reward;
  observation_.done = result.done();
  observation_.terminal = result.terminal;
  observation_.success = result.success;
  observation_.step = static_cast<uint32_t>(task_->steps());
  for (int j = 0; j < 2; ++j) {
    joint_state_.velocity[j] = std::clamp(static_cast<double>(action[j]), -1.0, 1.0);
  }
  sim_time_ += dt_;
  publish();
}

void ArmSimNode::publishClock() {
  rosgraph_msgs::Clock clock;
  clock.clock = sim_time_;
  clock_pub_.publish(clock);
}

void ArmSimNode::publish() {
  const ros::Time stamp = real_time_ ? ros::Time::now() : sim_time_;
  if (publish_clock_) publishClock();
  observation_.header.stamp = stamp;
  observation_.header.frame_id = frame_prefix_ + task_->geometry().base_frame;

  const auto q = task_->jointAngles();
  joint_state_.header.stamp = stamp;
  joint_state_.position[0] = q[0];
  joint_state_.position[1] = q[1];
  joint_state_pub_.publish(joint_state_);

  // Frames in metres (REP 103), relative to the base; the task works in pixels.
  const ArmGeometry& g = task_->geometry();
  const double px = task_->config().pixels_per_metre;
  const double centre = task_->config().plane_size / 2.0;
  const auto goal = task_->goal();
  // With several environments each arm's frames carry its prefix (env0/base_link, ...), so the
  // arms stay apart in tf.
  const std::string base = frame_prefix_ + g.base_frame, link1 = frame_prefix_ + g.link1_frame,
                    link2 = frame_prefix_ + g.link2_frame;
  std::vector<geometry_msgs::TransformStamped> frames;
  if (publish_link_tf_) {
    frames.push_back(planarTransform(stamp, base, link1, 0.0, 0.0, q[0]));
    frames.push_back(planarTransform(stamp, link1, link2, g.link1_length, 0.0, q[1]));
    frames.push_back(planarTransform(stamp, link2, frame_prefix_ + g.finger_frame, g.link2_length, 0.0, 0.0));
  }
  frames.push_back(
      planarTransform(stamp, base, frame_prefix_ + "goal", (goal[0] - centre) / px, (goal[1] - centre) / px, 0.0));
  tf_.sendTransform(frames);
  observation_pub_.publish(observation_);
}

void ArmSimNode::onCommand(const ArmCommand::ConstPtr& command) {
  const ros::WallTime arrived = ros::WallTime::now();
  if (command->action.size() != static_cast<size_t>(ArmTask::kActionSize)) {
    diagnostics_->refused();
    ROS_ERROR_THROTTLE(1.0, "arm_sim: ignored a command with %zu values (expected %d)", command->action.size(),
                       ArmTask::kActionSize);
    return;
  }
  for (float a : command->action) {
    if (!std::isfinite(a)) {
      diagnostics_->refused();
      ROS_ERROR_THROTTLE(1.0, "arm_sim: ignored a command with a NaN or infinite value");
      return;
    }
  }
  if (real_time_) {
    held_action_[0] = command->action[0];
    held_action_[1] = command->action[1];
    diagnostics_->answered();
    return;
  }
  if (observation_.done || command->step != observation_.step) {
    ++stale_commands_;
    diagnostics_->refused();
    ROS_WARN_THROTTLE(1.0,
                      "arm_sim: ignored %lu commands that did not answer the current observation "
                      "(episode %u, step %u%s)",
                      static_cast<unsigned long>(stale_commands_), observation_.episode, observation_.step,
                      observation_.done ? ", episode over: call reset" : "");
    return;
  }
  stepWith(command->action.data());
  diagnostics_->answered((ros::WallTime::now() - arrived).toSec());  // the step and its messages
}

bool ArmSimNode::onReset(ResetEpisode::Request& request, ResetEpisode::Response& response) {
  startEpisode(request.seed);
  response.observation = observation_;
  return true;
}

void ArmSimNode::onRealTimeTick(const ros::WallTimerEvent&) {
  if (observation_.done) {
    startEpisode(episode_);
    return;
  }
  stepWith(held_action_);
}

}  // namespace nodes
}  // namespace bamddpg
