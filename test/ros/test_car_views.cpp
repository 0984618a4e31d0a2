// The car's odometry, transform and scans from a CarState, by hand-computed numbers: REP 103
// (counter-clockwise angles, x forward, y left), REP 105 frames, REP 117 readings.
#include <gtest/gtest.h>

#include <cmath>

#include "../../src/nodes/car_views.h"
#include "bamddpg/envs/torcs/scr_client.h"

using namespace bamddpg;
using namespace bamddpg::nodes;

namespace {

CarState turnedCar() {
  CarState s;
  s.header.stamp = ros::Time(12, 500000000);
  s.x = 100.0;
  s.y = -20.0;
  s.yaw = M_PI / 2;  // heading along +y
  s.speed_x = 30.0;
  s.speed_y = -1.5;
  s.has_pose = true;
  return s;
}

}  // namespace

TEST(CarViews, OdometryAndTransformCarryThePoseAndTheSpeedsInTheirFrames) {
  const CarFrames frames{"env1/odom", "env1/base_link"};
  const CarState s = turnedCar();
  const nav_msgs::Odometry odom = toOdometry(s, frames, 0.25);
  EXPECT_EQ(odom.header.frame_id, "env1/odom");
  EXPECT_EQ(odom.child_frame_id, "env1/base_link");
  EXPECT_EQ(odom.header.stamp, s.header.stamp);
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.x, 100.0);
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.y, -20.0);
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.z, 0.0);
  // A quarter turn about z: (0, 0, sin(pi/4), cos(pi/4)).
  EXPECT_NEAR(odom.pose.pose.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(odom.pose.pose.orientation.w, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(odom.twist.twist.linear.x, 30.0);  // in the child frame: forward
  EXPECT_DOUBLE_EQ(odom.twist.twist.linear.y, -1.5);  // drifting right
  EXPECT_DOUBLE_EQ(odom.twist.twist.angular.z, 0.25);
  EXPECT_GT(odom.pose.covariance[14], 1.0) << "z is not measured";
  EXPECT_LT(odom.pose.covariance[0], 1e-3);

  const geometry_msgs::TransformStamped t = toTransform(s, frames);
  EXPECT_EQ(t.header.frame_id, "env1/odom");
  EXPECT_EQ(t.child_frame_id, "env1/base_link");
  EXPECT_DOUBLE_EQ(t.transform.translation.x, 100.0);
  EXPECT_EQ(t.transform.rotation.z, odom.pose.pose.orientation.z);
}

TEST(CarViews, TheTrackRaysBecomeAScanCounterClockwiseWithNanBetweenUnevenRays) {
  // The reference client's angles: 5 degrees apart near the axis, 15 at the sides.
  const auto angles = defaultScrTrackAngles();
  const RayLayout layout(std::vector<double>(angles.begin(), angles.end()));
  ASSERT_EQ(layout.bins(), 37u);  // -90..90 in steps of 5
  std::array<double, kScrTrackSensors> readings;
  for (size_t i = 0; i < readings.size(); ++i) readings[i] = 10.0 + static_cast<double>(i);
  readings[0] = 200.0;  // SCR's -90 degrees: nothing within reach
  readings[18] = -1.0;  // off the track
  std_msgs::Header header;
  header.frame_id = "base_link";
  const sensor_msgs::LaserScan scan = layout.scan(readings.data(), header, 200.0);
  EXPECT_EQ(scan.header.frame_id, "base_link");
  EXPECT_NEAR(scan.angle_min, -M_PI / 2, 1e-6);
  EXPECT_NEAR(scan.angle_max, M_PI / 2, 1e-6);
  EXPECT_NEAR(scan.angle_increment, 5.0 * M_PI / 180.0, 1e-7);
  EXPECT_FLOAT_EQ(scan.range_max, 200.0f);
  // SCR counts clockwise: its +90 (to the right, readings[18]) is the scan's first bin, -90
  // (to the left, readings[0]) its last, straight ahead (readings[9]) the middle one.
  EXPECT_TRUE(std::isnan(scan.ranges[0])) << "off the track: no measurement";
  EXPECT_TRUE(std::isinf(scan.ranges[36]) && scan.ranges[36] > 0) << "nothing within 200 m";
  EXPECT_FLOAT_EQ(scan.ranges[18], 19.0f);
  EXPECT_FLOAT_EQ(scan.ranges[17], 20.0f);  // SCR +5 degrees: readings[10], 5 degrees right
  EXPECT_FLOAT_EQ(scan.ranges[19], 18.0f);  // SCR -5: readings[8]
  EXPECT_FLOAT_EQ(scan.ranges[3], 27.0f);   // SCR +75 degrees: readings[17], bin (90 - 75) / 5
  EXPECT_TRUE(std::isnan(scan.ranges[1])) << "no ray at -85 degrees";
  int rays = 0;
  for (float r : scan.ranges) rays += std::isnan(r) ? 0 : 1;
  EXPECT_EQ(rays, 18);  // 19 rays, one of them off the track
}

TEST(CarViews, FocusRaysAndBadLayouts) {
  const RayLayout focus(focusAngles(0.0));
  ASSERT_EQ(focus.bins(), 5u);
  const double readings[5] = {1, 2, 3, 4, 5};
  const sensor_msgs::LaserScan scan = focus.scan(readings, std_msgs::Header(), 200.0);
  EXPECT_NEAR(scan.angle_min, -2.0 * M_PI / 180.0, 1e-7);
  EXPECT_FLOAT_EQ(scan.ranges[0], 5.0f);  // focus + 2 degrees clockwise: the scan's rightmost
  EXPECT_FLOAT_EQ(scan.ranges[4], 1.0f);
  EXPECT_THROW(RayLayout({0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(RayLayout({10.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(RayLayout({}), std::invalid_argument);
  EXPECT_THROW(RayLayout({-90.0, -89.99, 90.0}), std::invalid_argument) << "18001 bins";
}

// One pose per 0.2 s of the race, from the race's start; a new race starts the line again.
TEST(CarViews, TheDrivenPathKeepsAPosePerSpacingOfTheCurrentRace) {
  DrivenPath path(CarFrames{"env1/odom", "env1/base_link"}, 0.2, 3);
  CarState state;
  state.has_pose = true;
  state.race = 1;
  for (int step = 0; step < 30; ++step) {
    state.step = static_cast<uint32_t>(step);
    state.header.stamp = ros::Time(0.02 * step);
    state.x = step;
    state.yaw = M_PI / 2;
    path.add(state);
  }
  ASSERT_EQ(path.path().poses.size(), 3u) << "at most the capacity, the oldest gone";
  EXPECT_EQ(path.path().header.frame_id, "env1/odom");
  EXPECT_NEAR(path.path().poses.back().pose.position.x - path.path().poses.front().pose.position.x, 20.0, 1.01);
  EXPECT_NEAR(path.path().poses.back().pose.orientation.z, std::sqrt(0.5), 1e-9);
  state.race = 2;
  state.header.stamp = ros::Time(0.62);
  EXPECT_TRUE(path.add(state));
  EXPECT_EQ(path.path().poses.size(), 1u);
  state.has_pose = false;
  state.header.stamp = ros::Time(5.0);
  EXPECT_FALSE(path.add(state)) << "a server without the pose extension draws no line";
  EXPECT_THROW(DrivenPath(CarFrames{}, 0.0, 10), std::invalid_argument);
}

TEST(CarViews, TheTrackMarkersCloseBothBordersAndTileTheSurfaceBetweenThem) {
  const CarFrames frames{"env2/odom", "env2/base_link"};
  const std::vector<BorderPoint> borders = {{0, 5, 0, -5}, {100, 5, 100, -5}, {100, 105, 90, 105}};
  const visualization_msgs::MarkerArray array = trackMarkers(borders, frames);
  ASSERT_EQ(array.markers.size(), 5u);
  const auto& surface = array.markers[0];
  const auto& left = array.markers[1];
  const auto& right = array.markers[2];
  const auto& car = array.markers[3];
  const auto& middle = array.markers[4];
  EXPECT_EQ(middle.header.frame_id, "env2/odom");
  EXPECT_EQ(middle.type, visualization_msgs::Marker::LINE_LIST);
  ASSERT_EQ(middle.points.size(), 4u) << "dashes: samples 0-1 and 2-0, the loop closed";
  EXPECT_EQ(middle.points[0].x, 0.0);
  EXPECT_EQ(middle.points[1].x, 100.0);
  EXPECT_EQ(middle.points[1].y, 0.0);
  EXPECT_EQ(middle.points[2].x, 95.0);
  EXPECT_EQ(middle.points[2].y, 105.0);
  EXPECT_EQ(middle.points[3].x, 0.0);
  for (const auto* m : {&surface, &left, &right}) EXPECT_EQ(m->header.frame_id, "env2/odom");
  EXPECT_EQ(surface.type, visualization_msgs::Marker::TRIANGLE_LIST);
  ASSERT_EQ(surface.points.size(), 3u * 6u) << "two triangles between each pair of samples, the loop closed";
  // The closing quad joins the last samples to the first: its last corner is the first right point.
  EXPECT_EQ(surface.points.back().x, 0.0);
  EXPECT_EQ(surface.points.back().y, -5.0);
  EXPECT_EQ(left.type, visualization_msgs::Marker::LINE_STRIP);
  ASSERT_EQ(left.points.size(), 4u);
  EXPECT_EQ(left.points.front().x, left.points.back().x);
  EXPECT_EQ(left.points.front().y, left.points.back().y);
  EXPECT_EQ(right.points[2].x, 90.0);
  EXPECT_EQ(right.points[2].y, 105.0);
  EXPECT_NE(left.id, right.id);
  EXPECT_EQ(car.header.frame_id, "env2/base_link");
  EXPECT_EQ(car.type, visualization_msgs::Marker::CUBE);
  EXPECT_TRUE(car.frame_locked);
  EXPECT_GT(car.scale.x, car.scale.y) << "the box lies along the car's x axis (forward)";
  EXPECT_DOUBLE_EQ(car.pose.position.z, car.scale.z / 2) << "the box stands on the track";
}
