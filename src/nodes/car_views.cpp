#include "car_views.h"

#include <tf2/LinearMath/Quaternion.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace bamddpg {
namespace nodes {

namespace {

geometry_msgs::Quaternion yawQuaternion(double yaw) {
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  geometry_msgs::Quaternion out;
  out.x = q.x();
  out.y = q.y();
  out.z = q.z();
  out.w = q.w();
  return out;
}

geometry_msgs::Point point(double x, double y, double z = 0.0) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

visualization_msgs::Marker marker(const std::string& frame, int id, int type, float r, float g, float b) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.ns = "track";
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = 1.0f;
  return m;
}

// TORCS's car1-trb1, roughly: long, wide, high (m).
constexpr double kCarLength = 4.6, kCarWidth = 1.9, kCarHeight = 1.2;

constexpr double kDegree = M_PI / 180.0;
constexpr long kHundredths = 100;  // the grid's resolution: 0.01 degree

}  // namespace

nav_msgs::Odometry toOdometry(const CarState& state, const CarFrames& frames, double yaw_rate) {
  nav_msgs::Odometry odom;
  odom.header.stamp = state.header.stamp;
  odom.header.frame_id = frames.odom;
  odom.child_frame_id = frames.base;
  odom.pose.pose.position.x = state.x;
  odom.pose.pose.position.y = state.y;
  odom.pose.pose.orientation = yawQuaternion(state.yaw);
  odom.twist.twist.linear.x = state.speed_x;
  odom.twist.twist.linear.y = state.speed_y;
  odom.twist.twist.linear.z = state.speed_z;
  odom.twist.twist.angular.z = yaw_rate;
  // The simulator's own pose: exact for x, y, yaw and the speeds; what is not measured (z, roll,
  // pitch) is marked unknown with a large variance, as REP 105's planar odometry does.
  for (int i : {0, 7, 35}) odom.pose.covariance[static_cast<size_t>(i)] = 1e-6;
  for (int i : {14, 21, 28}) odom.pose.covariance[static_cast<size_t>(i)] = 1e6;
  for (int i : {0, 7, 14, 35}) odom.twist.covariance[static_cast<size_t>(i)] = 1e-6;
  for (int i : {21, 28}) odom.twist.covariance[static_cast<size_t>(i)] = 1e6;
  return odom;
}

geometry_msgs::TransformStamped toTransform(const CarState& state, const CarFrames& frames) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = state.header.stamp;
  t.header.frame_id = frames.odom;
  t.child_frame_id = frames.base;
  t.transform.translation.x = state.x;
  t.transform.translation.y = state.y;
  t.transform.rotation = yawQuaternion(state.yaw);
  return t;
}

visualization_msgs::MarkerArray trackMarkers(const std::vector<BorderPoint>& borders, const CarFrames& frames) {
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker surface =
      marker(frames.odom, 0, visualization_msgs::Marker::TRIANGLE_LIST, 0.3f, 0.3f, 0.3f);
  visualization_msgs::Marker left = marker(frames.odom, 1, visualization_msgs::Marker::LINE_STRIP, 1.0f, 1.0f, 1.0f);
  visualization_msgs::Marker right = left;
  right.id = 2;
  left.scale.x = right.scale.x = 0.6;  // line width, m
  // The track's axis, which trackPos measures from: the line a driver keeping to it would drive,
  // beside the line the car does drive (the bridge's driven_path).
  // Dashed like a road's centre line: every other gap between samples (about 5 m each).
  visualization_msgs::Marker middle = marker(frames.odom, 4, visualization_msgs::Marker::LINE_LIST, 1.0f, 1.0f, 1.0f);
  middle.ns = "middle";
  middle.scale.x = 0.3;
  // Just above the surface, so that the lines are not hidden in it.
  for (size_t k = 0; k <= borders.size(); ++k) {
    const BorderPoint& p = borders[k % borders.size()];
    left.points.push_back(point(p.left_x, p.left_y, 0.05));
    right.points.push_back(point(p.right_x, p.right_y, 0.05));
    if (k == 0) continue;
    const BorderPoint& q = borders[k - 1];
    if (k % 2 == 1) {
      middle.points.push_back(point((q.left_x + q.right_x) / 2, (q.left_y + q.right_y) / 2, 0.05));
      middle.points.push_back(point((p.left_x + p.right_x) / 2, (p.left_y + p.right_y) / 2, 0.05));
    }
    for (const auto& corner : {point(q.left_x, q.left_y), point(q.right_x, q.right_y), point(p.left_x, p.left_y),
                               point(p.left_x, p.left_y), point(q.right_x, q.right_y), point(p.right_x, p.right_y)}) {
      surface.points.push_back(corner);
    }
  }
  visualization_msgs::Marker car = marker(frames.base, 3, visualization_msgs::Marker::CUBE, 0.85f, 0.1f, 0.1f);
  car.ns = "car";
  car.frame_locked = true;
  car.scale.x = kCarLength;
  car.scale.y = kCarWidth;
  car.scale.z = kCarHeight;
  car.pose.position.z = kCarHeight / 2;
  array.markers = {surface, left, right, car, middle};
  return array;
}

DrivenPath::DrivenPath(const CarFrames& frames, double spacing_s, size_t capacity)
    : spacing_s_(spacing_s), capacity_(capacity) {
  if (!(spacing_s > 0.0) || capacity < 2)
    throw std::invalid_argument("driven path: spacing must be > 0, capacity >= 2");
  path_.header.frame_id = frames.odom;
}

bool DrivenPath::add(const CarState& state) {
  if (!state.has_pose) return false;
  const double stamp_s = state.header.stamp.toSec();
  if (state.race != race_ || path_.poses.empty()) {
    race_ = state.race;
    path_.poses.clear();
  } else if (stamp_s - last_stamp_s_ < spacing_s_) {
    return false;
  }
  last_stamp_s_ = stamp_s;
  if (path_.poses.size() >= capacity_) path_.poses.erase(path_.poses.begin());
  geometry_msgs::PoseStamped pose;
  pose.header.frame_id = path_.header.frame_id;
  pose.header.stamp = state.header.stamp;
  pose.pose.position = point(state.x, state.y, 0.1);
  pose.pose.orientation.z = std::sin(state.yaw / 2);
  pose.pose.orientation.w = std::cos(state.yaw / 2);
  path_.poses.push_back(pose);
  path_.header.stamp = state.header.stamp;
  return true;
}

RayLayout::RayLayout(const std::vector<double>& clockwise_deg) {
  if (clockwise_deg.empty()) throw std::invalid_argument("ray layout: no rays");
  // Counter-clockwise (REP 103) in hundredths of a degree: the grid's step is their common divisor.
  std::vector<long> ccw;
  for (double a : clockwise_deg) {
    if (!std::isfinite(a)) throw std::invalid_argument("ray layout: an angle is not finite");
    ccw.push_back(std::lround(-a * kHundredths));
  }
  long step = 0;
  for (size_t i = 1; i < ccw.size(); ++i) {
    if (ccw[i] >= ccw[i - 1]) throw std::invalid_argument("ray layout: the angles must rise clockwise, each once");
    step = std::gcd(step, ccw[i - 1] - ccw[i]);
  }
  if (step == 0) step = 1;  // a single ray
  const long low = ccw.back();
  bins_ = static_cast<size_t>((ccw.front() - low) / step) + 1;
  if (bins_ > kMaxBins) throw std::invalid_argument("ray layout: the angles need more than 3601 bins");
  angle_min_ = static_cast<double>(low) / kHundredths * kDegree;
  increment_ = static_cast<double>(step) / kHundredths * kDegree;
  for (long a : ccw) bin_of_ray_.push_back(static_cast<size_t>((a - low) / step));
}

sensor_msgs::LaserScan RayLayout::scan(const double* readings, const std_msgs::Header& header, double range_max) const {
  sensor_msgs::LaserScan scan;
  scan.header = header;
  scan.angle_min = static_cast<float>(angle_min_);
  scan.angle_increment = static_cast<float>(increment_);
  scan.angle_max = static_cast<float>(angle_min_ + increment_ * static_cast<double>(bins_ - 1));
  scan.range_min = 0.0f;
  scan.range_max = static_cast<float>(range_max);
  scan.ranges.assign(bins_, std::numeric_limits<float>::quiet_NaN());
  for (size_t i = 0; i < bin_of_ray_.size(); ++i) {
    const double r = readings[i];
    scan.ranges[bin_of_ray_[i]] = !(r >= 0.0)      ? std::numeric_limits<float>::quiet_NaN()
                                  : r >= range_max ? std::numeric_limits<float>::infinity()
                                                   : static_cast<float>(r);
  }
  return scan;
}

std::vector<double> focusAngles(double focus_deg) {
  return {focus_deg - 2.0, focus_deg - 1.0, focus_deg, focus_deg + 1.0, focus_deg + 2.0};
}

}  // namespace nodes
}  // namespace bamddpg
