// The car as ROS's own tools see it: odometry and the odom -> base_link transform from the pose
// extension of CarState, and the track and focus rays as laser scans (REP 103 / 105 / 117).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/LaserScan.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "bamddpg/CarState.h"
#include "bamddpg/envs/torcs/track_borders.h"

namespace bamddpg {
namespace nodes {

struct CarFrames {
  std::string odom = "odom";
  std::string base = "base_link";
};

// The car in `frames.odom` (the track's x, y and heading; planar, so z is 0) with its velocity in
// `frames.base`; `yaw_rate` in rad/s (SCR sends none: the caller differentiates the heading).
nav_msgs::Odometry toOdometry(const CarState& state, const CarFrames& frames, double yaw_rate);
geometry_msgs::TransformStamped toTransform(const CarState& state, const CarFrames& frames);

// SCR's rays are given in degrees clockwise from the car's heading; a LaserScan needs evenly spaced
// counter-clockwise angles. The layout puts every ray on a grid of the angles' common step, so
// rays with uneven spacing (the track sensors' -90, -75, ..., -5, 0, 5, ...) land in their own
// bins and the bins between them hold NaN (no measurement).
class RayLayout {
 public:
  // Throws std::invalid_argument when the angles are unsorted, repeated or too fine for a grid
  // of at most kMaxBins bins (steps below 0.01 degree).
  explicit RayLayout(const std::vector<double>& clockwise_deg);
  // The rays' readings in a scan in `frame`: a reading below 0 (SCR's -1: off the track, none)
  // is NaN, one at or beyond range_max (no edge within reach) is +inf.
  sensor_msgs::LaserScan scan(const double* readings, const std_msgs::Header& header, double range_max) const;
  size_t bins() const { return bins_; }

  static constexpr size_t kMaxBins = 3601;

 private:
  double angle_min_ = 0.0;  // rad, counter-clockwise
  double increment_ = 0.0;
  size_t bins_ = 0;
  std::vector<size_t> bin_of_ray_;
};

// The track for rviz: its surface (triangles), its two borders and its middle (closed lines) in
// `frames.odom`, and the car as a box in `frames.base`, which rviz moves with tf. Latched once
// per track, so the stamps are 0: rviz takes the newest transform. Markers: surface, left,
// right, car, middle.
visualization_msgs::MarkerArray trackMarkers(const std::vector<BorderPoint>& borders, const CarFrames& frames);

// The line a car drives: its poses in `frames.odom`, one per `spacing_s` of simulated time,
// from the start of the race it is in, at most `capacity` (the oldest go first).
class DrivenPath {
 public:
  DrivenPath(const CarFrames& frames, double spacing_s, size_t capacity);
  // True when the state added a pose (a new race starts the path again).
  bool add(const CarState& state);
  const nav_msgs::Path& path() const { return path_; }

 private:
  double spacing_s_;
  size_t capacity_;
  uint32_t race_ = 0;
  double last_stamp_s_ = -1.0;
  nav_msgs::Path path_;
};

// The angles of the five focus rays around `focus_deg` (SCR: focus - 2 .. focus + 2, clockwise).
std::vector<double> focusAngles(double focus_deg);

}  // namespace nodes
}  // namespace bamddpg
