// What the trainer needs from an environment served by other nodes, beyond the core's interface.
#pragma once

#include <ros/ros.h>

#include <stdexcept>

#include "bamddpg/envs/environment.h"

namespace bamddpg {
namespace nodes {

// Thrown out of reset() and step() when ROS shuts down, so the caller can save and exit.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RosEnvironment : public Environment {
 public:
  // Subscribers of the command topic: the environment's node, and a recorder when there is one.
  virtual uint32_t commandSubscribers() const = 0;
  // Simulated time of the latest observation.
  virtual ros::Time stamp() const = 0;
  // Simulated seconds per step, for the episode summaries.
  virtual double stepSeconds() const = 0;
  // The simulator is another node: steps and resets side by side (each environment calls its own
  // bridge's restart_race).
  bool waitsOnASimulator() const override { return true; }
  // States that were not finite and so ended an episode or replaced a race (for diagnostics).
  virtual uint64_t nonFiniteStates() const { return 0; }
};

}  // namespace nodes
}  // namespace bamddpg
