// Helpers of the rostests: waiting in wall time (sim time stands still between lockstep steps), and
// (child_process.h) running a node as a child process to check how it starts or fails.
#pragma once

#include <ros/ros.h>

#include <functional>

#include "../common/child_process.h"

namespace bamddpg_test {

// Polls `done` until it holds or `seconds` of wall time have passed; returns its last value.
inline bool waitUntil(const std::function<bool()>& done, double seconds) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!done() && ros::WallTime::now() < deadline) ros::WallDuration(0.005).sleep();
  return done();
}

}  // namespace bamddpg_test
