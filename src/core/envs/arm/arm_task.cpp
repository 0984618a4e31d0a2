#include "bamddpg/envs/arm/arm_task.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace bamddpg {

namespace {
constexpr double kTwoPi = 6.283185307179586;
}

void ArmTaskConfig::validate() const {
  auto positive = [](const char* field, double value) {
    if (!(value > 0.0))
      throw std::invalid_argument(std::string("arm task: ") + field + " = " + std::to_string(value) + " must be > 0");
  };
  positive("pixels_per_metre", pixels_per_metre);
  positive("plane_size", plane_size);
  positive("dt", dt);
  positive("goal_radius", goal_radius);
  if (hold_steps < 0) throw std::invalid_argument("arm task: hold_steps must be >= 0");
  if (max_steps < 1) throw std::invalid_argument("arm task: max_steps must be >= 1");
  if (!(goal_min <= goal_max)) throw std::invalid_argument("arm task: goal_min must not exceed goal_max");
}

ArmTask::ArmTask(const ArmGeometry& geometry, const ArmTaskConfig& config) : geometry_(geometry), config_(config) {
  config_.validate();
  if (!(geometry.link1_length > 0.0 && geometry.link2_length > 0.0)) {
    throw std::invalid_argument("arm task: link lengths must be positive");
  }
  link1_px_ = geometry.link1_length * config_.pixels_per_metre;
  link2_px_ = geometry.link2_length * config_.pixels_per_metre;
  centre_ = config_.plane_size / 2.0;
}

double ArmTask::limit(const ArmJoint& joint, double angle) const {
  if (joint.continuous) {
    angle = std::fmod(angle, kTwoPi);
    return angle < 0.0 ? angle + kTwoPi : angle;
  }
  return std::clamp(angle, joint.lower, joint.upper);
}

void ArmTask::reset(uint64_t episode_seed, Scalar* state) {
  Rng rng(episode_seed);
  std::uniform_real_distribution<double> goal(config_.goal_min, config_.goal_max);
  std::uniform_real_distribution<double> angle(0.0, kTwoPi);
  const double gx = goal(rng);
  const double gy = goal(rng);
  const double shoulder = angle(rng);
  const double elbow = angle(rng);
  resetTo(gx, gy, shoulder, elbow, state);
}

void ArmTask::resetTo(double goal_x, double goal_y, double shoulder, double elbow, Scalar* state) {
  goal_x_ = goal_x;
  goal_y_ = goal_y;
  q1_ = limit(geometry_.shoulder, shoulder);
  q2_ = limit(geometry_.elbow, elbow);
  on_goal_ = 0;
  steps_ = 0;
  observe(state);
}

std::array<double, 2> ArmTask::elbowPosition() const {
  return {centre_ + link1_px_ * std::cos(q1_), centre_ + link1_px_ * std::sin(q1_)};
}

std::array<double, 2> ArmTask::fingerPosition() const {
  const auto e = elbowPosition();
  return {e[0] + link2_px_ * std::cos(q1_ + q2_), e[1] + link2_px_ * std::sin(q1_ + q2_)};
}

double ArmTask::fingerDistance() const {
  const auto f = fingerPosition();
  return std::hypot(f[0] - goal_x_, f[1] - goal_y_);
}

void ArmTask::observe(Scalar* state) const {
  const auto e = elbowPosition();
  const auto f = fingerPosition();
  const double half = config_.plane_size / 2.0;
  state[0] = on_goal_ > 0 ? Scalar(1) : Scalar(0);
  state[1] = static_cast<Scalar>((e[0] - goal_x_) / half);
  state[2] = static_cast<Scalar>((e[1] - goal_y_) / half);
  state[3] = static_cast<Scalar>((f[0] - goal_x_) / half);
  state[4] = static_cast<Scalar>((f[1] - goal_y_) / half);
  state[5] = static_cast<Scalar>((centre_ - goal_x_) / half);
  state[6] = static_cast<Scalar>((centre_ - goal_y_) / half);
}

StepResult ArmTask::step(const Scalar* action, Scalar* next_state) {
  for (int i = 0; i < kActionSize; ++i) {
    if (!std::isfinite(action[i]))
      throw std::invalid_argument("arm task: action " + std::to_string(i) + " is not finite");
  }
  const double a1 = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
  const double a2 = std::clamp(static_cast<double>(action[1]), -1.0, 1.0);
  q1_ = limit(geometry_.shoulder, q1_ + a1 * config_.dt);
  q2_ = limit(geometry_.elbow, q2_ + a2 * config_.dt);
  ++steps_;

  // Eq. 11: r = -d / 200 + I[d < delta] + 10 I[eta > 50].
  StepResult result;
  const double d = fingerDistance();
  double reward = -d / (config_.plane_size / 2.0);
  if (d < config_.goal_radius) {
    reward += 1.0;
    ++on_goal_;
    if (on_goal_ > config_.hold_steps) {
      reward += config_.success_bonus;
      result.terminal = true;
      result.success = true;
    }
  } else {
    on_goal_ = 0;
  }
  result.reward = static_cast<Scalar>(reward);
  result.truncated = !result.terminal && steps_ >= config_.max_steps;
  observe(next_state);
  return result;
}

}  // namespace bamddpg
