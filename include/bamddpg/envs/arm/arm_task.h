// The 2D robot arm benchmark (paper section 4.1, reward eq. 11), in the reference task's units.
//
// Positions are in the reference's pixels (100 px = 1 m) on a 400 x 400 plane with the base at
// (200, 200), so rewards and observations match the published task. Joint 2 is relative to
// link 1, as in the URDF chain (the reference keeps absolute link angles; the reachable set and
// the reward are the same). Goals are uniform in [100, 300]^2 (no clipping to the bounds) and the
// start angles uniform in [0, 2 pi), both drawn from the episode seed so episodes can be replayed.
#pragma once

#include <array>
#include <string>

#include "bamddpg/envs/arm/arm_geometry.h"
#include "bamddpg/envs/environment.h"

namespace bamddpg {

struct ArmTaskConfig {
  double pixels_per_metre = 100.0;
  double plane_size = 400.0;  // px; the base sits in the middle
  double dt = 0.1;            // s per step; a joint turns by action * dt rad
  double goal_radius = 15.0;  // px: "on goal" when the finger is closer than this
  int hold_steps = 50;        // success once the on-goal counter exceeds this
  double success_bonus = 10.0;
  int max_steps = 200;      // reference MAX_EP_STEPS
  double goal_min = 100.0;  // px, per coordinate
  double goal_max = 300.0;
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

class ArmTask : public Environment {
 public:
  static constexpr int kStateSize = 7;
  static constexpr int kActionSize = 2;

  ArmTask(const ArmGeometry& geometry, const ArmTaskConfig& config);

  int stateSize() const override { return kStateSize; }
  int actionSize() const override { return kActionSize; }
  void reset(uint64_t episode_seed, Scalar* state) override;
  StepResult step(const Scalar* action, Scalar* next_state) override;

  // Starts an episode from given conditions (px, rad).
  void resetTo(double goal_x, double goal_y, double shoulder, double elbow, Scalar* state);

  // Current pose, in px on the plane.
  std::array<double, 2> elbowPosition() const;
  std::array<double, 2> fingerPosition() const;
  std::array<double, 2> goal() const { return {goal_x_, goal_y_}; }
  std::array<double, 2> jointAngles() const { return {q1_, q2_}; }
  double fingerDistance() const;
  int onGoalCounter() const { return on_goal_; }
  int steps() const { return steps_; }
  const ArmGeometry& geometry() const { return geometry_; }
  const ArmTaskConfig& config() const { return config_; }

 private:
  double limit(const ArmJoint& joint, double angle) const;
  void observe(Scalar* state) const;

  ArmGeometry geometry_;
  ArmTaskConfig config_;
  double link1_px_, link2_px_, centre_;
  double q1_ = 0, q2_ = 0, goal_x_ = 0, goal_y_ = 0;
  int on_goal_ = 0;
  int steps_ = 0;
};

}  // namespace bamddpg
