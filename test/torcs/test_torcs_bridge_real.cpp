// torcs_bridge_node with the real TORCS: identify, drive N steps, restart through the service
// (a new race on the grid), drive to the end of the one-lap race (the server's shutdown), and the
// bridge's next race; the diagnostics count it all. Prints the bridge's steps per second.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <map>
#include <mutex>

#include "../ros/test_helpers.h"
#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/RestartRace.h"
#include "bamddpg/envs/torcs_task.h"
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
  uint32_t race() { std::lock_guard<std::mutex> lock(mutex_); return race_; }
  uint32_t step() { std::lock_guard<std::mutex> lock(mutex_); return step_; }
  long packets() { std::lock_guard<std::mutex> lock(mutex_); return packets_; }
  double maxSpeed() { std::lock_guard<std::mutex> lock(mutex_); return max_speed_; }
  double firstLapTime(uint32_t race) { std::lock_guard<std::mutex> lock(mutex_); return first_lap_time_[race]; }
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

  // Restart through the service: a new race on the grid, counted from step 0.
  ros::ServiceClient restart = nh.serviceClient<bamddpg::RestartRace>("/real/restart_race");
  ASSERT_TRUE(restart.waitForExistence(ros::Duration(10.0)));
  // A track that is not installed is refused with the reason; the race goes on.
  bamddpg::RestartRace bad;
  bad.request.track = "road/nowhere";
  ASSERT_TRUE(restart.call(bad));
  EXPECT_FALSE(bad.response.success);
  EXPECT_NE(bad.response.message.find("road/nowhere"), std::string::npos) << bad.response.message;
  const long steps_then = driver.step();
  ASSERT_TRUE(waitUntil([&] { return driver.race() == 1 && driver.step() >= steps_then + 50; }, 10.0))
      << "the race stopped after a refused restart";
  bamddpg::RestartRace srv;
  ASSERT_TRUE(restart.call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.race, 2u);
  ASSERT_TRUE(waitUntil([&] { return driver.race() == 2 && driver.step() >= 10; }, 30.0));
  EXPECT_LT(driver.firstLapTime(2), 0.0) << "a new race starts before the start signal";

  // Drive the one-lap race to its end: the server shuts it down and the bridge starts race 3.
  const ros::WallTime start = ros::WallTime::now();
  const long packets_before = driver.packets();
  ASSERT_TRUE(waitUntil([&] { return driver.race() == 3; }, 150.0)) << "race 2 reached step " << driver.step();
  const double seconds = (ros::WallTime::now() - start).toSec();
  std::printf("bridge + ROS + axis driver: %ld packets in %.2f s = %.0f steps/s (the lap and a race start)\n",
              driver.packets() - packets_before, seconds, (driver.packets() - packets_before) / seconds);

  ASSERT_TRUE(waitUntil([&] { return driver.value("server shutdowns") >= 1.0; }, 5.0));
  EXPECT_GE(driver.value("races started"), 3.0);
  EXPECT_GE(driver.value("identifications"), 3.0);
  EXPECT_EQ(driver.value("bad packets"), 0.0);
  EXPECT_EQ(driver.value("foreign packets"), 0.0);
  EXPECT_EQ(driver.value("simulator deaths"), 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_torcs_bridge_real");
  return RUN_ALL_TESTS();
}
