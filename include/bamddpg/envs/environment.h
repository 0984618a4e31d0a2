// What the training loop needs from a task: reset to reproducible initial conditions, and step.
#pragma once

#include <cstdint>
#include <string>

#include "bamddpg/util/types.h"

namespace bamddpg {

struct StepResult {
  Scalar reward = 0;
  bool terminal = false;   // a true end (success, crash): no value beyond this state
  bool truncated = false;  // cut by a step limit: the state still has a value
  bool success = false;
  bool done() const { return terminal || truncated; }
};

class Environment {
 public:
  virtual ~Environment() = default;
  virtual int stateSize() const = 0;
  virtual int actionSize() const = 0;
  // Starts an episode and writes its first state. Equal seeds give equal episodes, which is what
  // lets an evaluation run every policy on the same episodes.
  virtual void reset(uint64_t episode_seed, Scalar* state) = 0;
  // Applies an action in [-1, 1]^actionSize() (clipped by the environment) and writes the next state.
  virtual StepResult step(const Scalar* action, Scalar* next_state) = 0;
  // True when reset() and step() mostly wait for another process (a simulator over UDP or ROS)
  // and may run on another thread while other environments do: the training loop then steps
  // several such environments side by side, so their simulators compute at the same time.
  // Computations in this process (the arm) stay on the loop's thread, where they cost no hand-off.
  virtual bool waitsOnASimulator() const { return false; }
  // Whether reset() may run side by side with other environments' too (when they all wait on
  // simulators).
  virtual bool resetsSideBySide() const { return waitsOnASimulator(); }
};

}  // namespace bamddpg
