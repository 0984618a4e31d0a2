// torcs_bridge_node with the real TORCS: identify, drive N steps (its odometry, tf, track scan and
// the track's markers agreeing with the car states), restart through the service
// (a new race on the grid), drive to the end of the one-lap race (the server's shutdown), and the
// bridge's next race; the diagnostics count it all. Prints the bridge's steps per second.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <cstdio>

#include <map>
#include <mutex>

#include "../ros/test_helpers.h"
#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/RestartRace.h"
#include "bamddpg/envs/torcs/scr_protocol.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "car_state_conversions.h"

using bamddpg_test::waitUntil;

namespace {

// Answers every packet with the fixed track-axis driver and remembers what it saw.
class AxisDriver {
 public:
  explicit AxisDriver(ros::NodeHandle& nh) {
    pub_ = nh.advertise<bamddpg::CarCommand>("/real/car_command", 10);
    sub_ = nh.subscribe("/real/car_state", 10, &AxisDriver::onState, this, ros::TransportHints().tcpNoDelay());
    diagnostics_ = nh.subscribe("/diagnostics", 10, &AxisDriver::onDiagnostics, this);
  }
  void onState(const bamddpg::CarState::ConstPtr& state) {
    const bamddpg::CarCommand command =
        bamddpg::nodes::toCommand(bamddpg::followTrackAxis(bamddpg::nodes::fromMessage(*state), 120.0), *state);
    pub_.publish(command);
    std::lock_guard<std::mutex> lock(mutex_);
    if (state->race != race_ || state->step == 0) first_lap_time_[state->race] = state->cur_lap_time;
    race_ = state->race;
    step_ = state->step;
    recent_[state->header.stamp] = *state;
    if (recent_.size() > 500) recent_.erase(recent_.begin());
    max_speed_ = std::max(max_speed_, state->speed_x);
    ++packets_;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& array) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& status : array->status) {
      if (status.name.find("SCR link") == std::string::npos) continue;
      for (const auto& kv : status.values) values_[kv.key] = std::stod(kv.value);
    }
  }
  uint32_t race() {
    std::lock_guard<std::mutex> lock(mutex_);
    return race_;
  }
  uint32_t step() {
    std::lock_guard<std::mutex> lock(mutex_);
    return step_;
  }
  long packets() {
    std::lock_guard<std::mutex> lock(mutex_);
    return packets_;
  }
  double maxSpeed() {
    std::lock_guard<std::mutex> lock(mutex_);
    return max_speed_;
  }
  double firstLapTime(uint32_t race) {
    std::lock_guard<std::mutex> lock(mutex_);
    return first_lap_time_[race];
  }
  // A recent state with this stamp (false when it is no longer kept).
  bool stateAt(const ros::Time& stamp, bamddpg::CarState& state) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto found = recent_.find(stamp);
    if (found == recent_.end()) return false;
    state = found->second;
    return true;
  }
  double value(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    return values_.count(key) ? values_[key] : -1.0;
  }

 private:
  ros::Publisher pub_;
  ros::Subscriber sub_, diagnostics_;
  std::mutex mutex_;
  uint32_t race_ = 0, step_ = 0;
  long packets_ = 0;
  double max_speed_ = 0;
  std::map<uint32_t, double> first_lap_time_;
  std::map<ros::Time, bamddpg::CarState> recent_;
  std::map<std::string, double> values_;
};

TEST(TorcsBridgeWithTorcs, IdentifiesDrivesRestartsAndFollowsTheRaceEnd) {
  ros::NodeHandle nh;
  AxisDriver driver(nh);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // Race 1: the bridge launched it; drive 1000 steps.
  ASSERT_TRUE(waitUntil([&] { return driver.race() == 1 && driver.step() >= 1000; }, 60.0)) << driver.step();
  EXPECT_GT(driver.maxSpeed(), 10.0) << "m/s: the car drives";

  // The car in ROS's tools: its odometry and tf agree with the state of the same stamp, and the
  // track scan holds that state's track rays (REP 117: SCR's 200 m is +inf, -1 is NaN).
  bamddpg::CarState odom_state;  // the car where the odometry saw it, for the markers below
  {
    tf2_ros::Buffer buffer;
    tf2_ros::TransformListener listener(buffer);
    sensor_msgs::LaserScan scan;
    nav_msgs::Odometry odom;
    std::mutex views;
    bool have_scan = false, have_odom = false;
    ros::Subscriber scan_sub =
        nh.subscribe<sensor_msgs::LaserScan>("/real/track_scan", 10, [&](const sensor_msgs::LaserScan::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(views);
          scan = *m;
          have_scan = true;
        });
    ros::Subscriber odom_sub =
        nh.subscribe<nav_msgs::Odometry>("/real/odom", 10, [&](const nav_msgs::Odometry::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(views);
          odom = *m;
          have_odom = true;
        });
    // A scan and an odometry whose states the driver holds: on a loaded machine either topic's
    // latest message can be ahead of the driver's car_state or, delivered late, behind the states it keeps.
    sensor_msgs::LaserScan seen;
    nav_msgs::Odometry seen_odom;
    bamddpg::CarState state;
    ASSERT_TRUE(waitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(views);
          seen = scan;
          seen_odom = odom;
          return have_scan && have_odom && driver.stateAt(seen.header.stamp, state) &&
                 driver.stateAt(seen_odom.header.stamp, odom_state);
        },
        10.0))
        << "no scan and odometry with the stamps of states the driver saw";
    EXPECT_EQ(seen.header.frame_id, "base_link");
    ASSERT_EQ(seen.ranges.size(), 37u);
    const auto angles = bamddpg::defaultScrTrackAngles();
    for (size_t i = 0; i < angles.size(); ++i) {
      const size_t bin =
          static_cast<size_t>(std::lround((90.0 - angles[i]) / 5.0));  // clockwise SCR, counter-clockwise scan
      const double ray = state.track[i];
      if (ray >= 200.0) {
        EXPECT_TRUE(std::isinf(seen.ranges[bin])) << "ray " << i;
      } else if (ray < 0.0) {
        EXPECT_TRUE(std::isnan(seen.ranges[bin])) << "ray " << i;
      } else {
        EXPECT_FLOAT_EQ(seen.ranges[bin], static_cast<float>(ray)) << "ray " << i;
      }
    }
    ASSERT_TRUE(odom_state.has_pose) << "our robot module sends the pose extension";
    EXPECT_EQ(seen_odom.header.frame_id, "odom");
    EXPECT_EQ(seen_odom.child_frame_id, "base_link");
    EXPECT_DOUBLE_EQ(seen_odom.pose.pose.position.x, odom_state.x);
    EXPECT_DOUBLE_EQ(seen_odom.twist.twist.linear.x, odom_state.speed_x);
    ASSERT_TRUE(waitUntil([&] { return buffer.canTransform("odom", "base_link", seen_odom.header.stamp); }, 5.0))
        << "no odom -> base_link transform at the odometry's stamp";
    const auto t = buffer.lookupTransform("odom", "base_link", seen_odom.header.stamp);
    EXPECT_NEAR(t.transform.translation.x, odom_state.x, 1e-9);
    EXPECT_NEAR(t.transform.translation.y, odom_state.y, 1e-9);
    const double yaw = 2.0 * std::atan2(t.transform.rotation.z, t.transform.rotation.w);  // a turn about z only
    EXPECT_NEAR(std::remainder(yaw - odom_state.yaw, 2 * M_PI), 0.0, 1e-9);
  }

  // Restart through the service: a new race on the grid, counted from step 0.
  ros::ServiceClient restart = nh.serviceClient<bamddpg::RestartRace>("/real/restart_race");
  ASSERT_TRUE(restart.waitForExistence(ros::Duration(10.0)));
  // A track that is not installed is refused with the reason; the race goes on.
  bamddpg::RestartRace bad;
  bad.request.track = "road/nowhere";
  ASSERT_TRUE(restart.call(bad));
  EXPECT_FALSE(bad.response.success);
  EXPECT_NE(bad.response.message.find("road/nowhere"), std::string::npos) << bad.response.message;
  // (A lap of CG1 takes about a second here: on a loaded machine race 1 may have ended on its own
  // by now, and the bridge gone on with the next; what counts is that the packets go on.)
  const long packets_then = driver.packets();
  ASSERT_TRUE(waitUntil([&] { return driver.packets() >= packets_then + 50; }, 10.0))
      << "the races stopped after a refused restart";
  const uint32_t race_before = driver.race();
  bamddpg::RestartRace srv;
  ASSERT_TRUE(restart.call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_GT(srv.response.race, race_before) << "a restart is served by a new race";
  const uint32_t restarted = srv.response.race;
  ASSERT_TRUE(waitUntil([&] { return driver.race() == restarted && driver.step() >= 10; }, 30.0));
  EXPECT_LT(driver.firstLapTime(restarted), 0.0) << "a new race starts before the start signal";

  // Drive the one-lap race to its end: the server shuts it down and the bridge starts the next.
  const ros::WallTime start = ros::WallTime::now();
  const long packets_before = driver.packets();
  ASSERT_TRUE(waitUntil([&] { return driver.race() == restarted + 1; }, 150.0))
      << "race " << restarted << " reached step " << driver.step();
  const double seconds = (ros::WallTime::now() - start).toSec();
  std::printf("bridge + ROS + axis driver: %ld packets in %.2f s = %.0f steps/s (the lap and a race start)\n",
              driver.packets() - packets_before, seconds, (driver.packets() - packets_before) / seconds);

  ASSERT_TRUE(waitUntil([&] { return driver.value("server shutdowns") >= 1.0; }, 5.0));
  EXPECT_GE(driver.value("races started"), 3.0);
  EXPECT_GE(driver.value("identifications"), 3.0);
  EXPECT_EQ(driver.value("bad packets"), 0.0);
  EXPECT_EQ(driver.value("foreign packets"), 0.0);
  EXPECT_EQ(driver.value("simulator deaths"), 0.0);

  // The track's markers, latched: a late subscriber gets them, once for the three races of one
  // track (published before the race 1 checks ended it would have run out). Where the car was, they
  // agree with what the car senses: its place between the borders is its track_pos, and the
  // borders are as far apart as its side rays (-90 and 90 degrees) reach.
  bamddpg_test::MessageLog<visualization_msgs::MarkerArray> marker_log(nh, "/real/track_markers", 10);
  ASSERT_TRUE(waitUntil([&] { return marker_log.size() > 0; }, 5.0)) << "no latched track markers";
  ros::WallDuration(0.5).sleep();
  const std::vector<visualization_msgs::MarkerArray> markers = marker_log.messages();
  EXPECT_EQ(markers.size(), 1u) << "the markers are published once per track";
  ASSERT_EQ(markers[0].markers.size(), 5u);
  const auto& left = markers[0].markers[1].points;
  const auto& right = markers[0].markers[2].points;
  EXPECT_EQ(markers[0].markers[1].header.frame_id, "odom");
  ASSERT_GT(left.size(), 300u) << "CG1 is 2 km long, sampled every 5 m or closer";
  ASSERT_EQ(left.size(), right.size());
  EXPECT_EQ(left.front().x, left.back().x);
  size_t nearest = 0;
  double best = 1e18;
  for (size_t k = 0; k < left.size(); ++k) {
    const double mx = (left[k].x + right[k].x) / 2 - odom_state.x, my = (left[k].y + right[k].y) / 2 - odom_state.y;
    if (mx * mx + my * my < best) best = mx * mx + my * my, nearest = k;
  }
  EXPECT_LT(std::sqrt(best), 10.0) << "m from the car to the nearest middle of the track";
  const double wx = left[nearest].x - right[nearest].x, wy = left[nearest].y - right[nearest].y;
  const double width = std::hypot(wx, wy);
  const double across =
      ((odom_state.x - right[nearest].x) * wx + (odom_state.y - right[nearest].y) * wy) / (width * width);
  std::printf(
      "track markers: %zu samples; the car %.2f m from the nearest middle, at %.3f between the borders "
      "(its track_pos %.3f); %.2f m between them (its side rays: %.2f m)\n",
      left.size() - 1, std::sqrt(best), 2.0 * across - 1.0, odom_state.track_pos, width,
      odom_state.track[0] + odom_state.track[18]);
  EXPECT_NEAR(2.0 * across - 1.0, odom_state.track_pos, 0.1) << "the car's place between the borders";
  ASSERT_LT(std::abs(odom_state.angle), 0.1) << "rad: the side rays measure the width only when the car is straight";
  EXPECT_NEAR(width, odom_state.track[0] + odom_state.track[18], 1.0) << "m of track between the borders";
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_torcs_bridge_real");
  return RUN_ALL_TESTS();
}
