// Before a node starts what a bag should hold from its first message: wait until rosbag record
// subscribed. It finds the topics a moment after they appear, and TORCS races and training run
// many times faster than real time, so a start without it would be missing from the bag.
#pragma once

#include <ros/ros.h>

#include <functional>

namespace bamddpg {
namespace nodes {

// Polls `subscribed` (the recorder's subscriptions, as the caller counts them) for up to
// `timeout_s` of wall time; whether it came true.
inline bool waitForRecorder(const std::function<bool()>& subscribed, double timeout_s = 30.0) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && !subscribed() && ros::WallTime::now() < deadline) ros::WallDuration(0.05).sleep();
  return subscribed();
}

}  // namespace nodes
}  // namespace bamddpg
