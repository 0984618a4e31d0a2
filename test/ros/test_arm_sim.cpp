// rostest of arm_sim_node in lockstep mode with /use_sim_time (arm_sim.test).
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <mutex>

#include "bamddpg/ArmCommand.h"
#include "bamddpg/ArmObservation.h"
#include "bamddpg/ResetEpisode.h"
#include "test_helpers.h"

namespace {

using bamddpg_test::waitUntil;

struct Recorder {
  std::mutex mutex;
  std::vector<bamddpg::ArmObservation> observations;
  std::vector<sensor_msgs::JointState> joints;
  std::vector<ros::Time> clocks;
  void onObservation(const bamddpg::ArmObservation::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    observations.push_back(*m);
  }
  void onJoints(const sensor_msgs::JointState::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    joints.push_back(*m);
  }
  void onClock(const rosgraph_msgs::Clock::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    clocks.push_back(m->clock);
  }
  size_t count() {
    std::lock_guard<std::mutex> lock(mutex);
    return observations.size();
  }
};

std::string topicType(const std::string& name) {
  ros::master::V_TopicInfo topics;
  ros::master::getTopics(topics);
  for (const auto& t : topics) {
    if (t.name == name) return t.datatype;
  }
  return "";
}

class ArmSimTest : public ::testing::Test {
 protected:
  void SetUp() override {
    obs_sub_ = nh_.subscribe("/env0/observation", 100, &Recorder::onObservation, &rec_);
    joint_sub_ = nh_.subscribe("/env0/joint_states", 100, &Recorder::onJoints, &rec_);
    clock_sub_ = nh_.subscribe("/clock", 100, &Recorder::onClock, &rec_);
    command_pub_ = nh_.advertise<bamddpg::ArmCommand>("/env0/command", 10);
    reset_ = nh_.serviceClient<bamddpg::ResetEpisode>("/env0/reset");
    ASSERT_TRUE(reset_.waitForExistence(ros::Duration(20.0)));
    ASSERT_TRUE(
        waitUntil([&] { return command_pub_.getNumSubscribers() > 0 && clock_sub_.getNumPublishers() > 0; }, 10));
  }

  bamddpg::ArmObservation resetWith(uint64_t seed) {
    bamddpg::ResetEpisode srv;
    srv.request.seed = seed;
    EXPECT_TRUE(reset_.call(srv));
    const uint32_t episode = srv.response.observation.episode;
    EXPECT_TRUE(waitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(rec_.mutex);
          return !rec_.observations.empty() && rec_.observations.back().episode == episode;
        },
        5));
    return srv.response.observation;
  }

  // Sends one command answering `step` and waits for the observation of step + 1.
  bamddpg::ArmObservation stepWith(uint32_t step, float a0, float a1) {
    bamddpg::ArmCommand command;
    command.step = step;
    command.action = {a0, a1};
    command_pub_.publish(command);
    EXPECT_TRUE(waitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(rec_.mutex);
          return rec_.observations.back().step == step + 1;
        },
        5))
        << "no observation for step " << step + 1;
    std::lock_guard<std::mutex> lock(rec_.mutex);
    return rec_.observations.back();
  }

  ros::NodeHandle nh_;
  Recorder rec_;
  ros::Subscriber obs_sub_, joint_sub_, clock_sub_;
  ros::Publisher command_pub_;
  ros::ServiceClient reset_;
};

}  // namespace

TEST_F(ArmSimTest, AdvertisesItsTopicsWithTheirTypes) {
  EXPECT_EQ(topicType("/env0/observation"), "bamddpg/ArmObservation");
  EXPECT_EQ(topicType("/env0/joint_states"), "sensor_msgs/JointState");
  EXPECT_EQ(topicType("/tf"), "tf2_msgs/TFMessage");
  EXPECT_EQ(topicType("/clock"), "rosgraph_msgs/Clock");
}

TEST_F(ArmSimTest, StepsOncePerCommandAndIgnoresStaleOnes) {
  resetWith(3);
  const size_t before = rec_.count();
  for (uint32_t step = 0; step < 20; ++step) stepWith(step, 0.5f, -0.5f);
  EXPECT_EQ(rec_.count() - before, 20u);
  // A command for an old step must not move the arm.
  bamddpg::ArmCommand stale;
  stale.step = 3;
  stale.action = {1.0f, 1.0f};
  command_pub_.publish(stale);
  ros::WallDuration(0.3).sleep();
  EXPECT_EQ(rec_.count() - before, 20u);
  // The simulator's diagnostics count the steps and the refused command (once a second).
  bamddpg_test::DiagnosticsWatch diagnostics(nh_, ": Simulator");
  auto count = [&](const std::string& key) {
    const std::string v = diagnostics.value(key);
    return v.empty() ? -1L : std::stol(v);
  };
  EXPECT_TRUE(waitUntil([&] { return count("commands refused") >= 1; }, 5));
  EXPECT_GE(count("commands answered"), 20);
  EXPECT_NE(diagnostics.value("commands per second"), "");
}

TEST_F(ArmSimTest, ResetWithASeedIsReproducible) {
  const bamddpg::ArmObservation a = resetWith(42);
  stepWith(0, 1.0f, 0.0f);
  const bamddpg::ArmObservation b = resetWith(42);
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(b.step, 0u);
  EXPECT_EQ(b.episode, a.episode + 1);
  EXPECT_NE(resetWith(43).state, a.state);
}

// arm_env.launch prefixes the frames with its namespace (env0/), so that several arms stay apart.
TEST_F(ArmSimTest, JointStatesAndTfAgreeWithTheObservation) {
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  resetWith(7);
  // The listener connects to /tf a moment after it is made and the lockstep simulator publishes
  // only when it steps: step until a step's frames have arrived.
  bamddpg::ArmObservation obs;
  bool available = false;
  for (uint32_t step = 0; step < 100 && !available; ++step) {
    obs = stepWith(step, 0.3f, 0.8f);
    available = waitUntil(
        [&] {
          return buffer.canTransform("env0/base_link", "env0/finger", obs.header.stamp) &&
                 buffer.canTransform("env0/base_link", "env0/goal", obs.header.stamp);
        },
        0.05);
  }
  ASSERT_TRUE(available) << "no tf frames arrived";
  EXPECT_EQ(obs.header.frame_id, "env0/base_link") << "arm_env.launch prefixes the frames with the namespace";
  ASSERT_TRUE(waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(rec_.mutex);
        return !rec_.joints.empty() && rec_.joints.back().header.stamp == obs.header.stamp;
      },
      2));
  sensor_msgs::JointState joints;
  {
    std::lock_guard<std::mutex> lock(rec_.mutex);
    joints = rec_.joints.back();
  }
  ASSERT_EQ(joints.name, (std::vector<std::string>{"shoulder", "elbow"}));
  EXPECT_EQ(joints.header.stamp, obs.header.stamp);
  const double q1 = joints.position[0], q2 = joints.position[1];
  // Forward kinematics in metres from the base; the observation holds (x - goal) / 200 px.
  const double fx = std::cos(q1) + std::cos(q1 + q2), fy = std::sin(q1) + std::sin(q1 + q2);
  const double ex = std::cos(q1), ey = std::sin(q1);

  const auto finger = buffer.lookupTransform("env0/base_link", "env0/finger", obs.header.stamp);
  EXPECT_NEAR(finger.transform.translation.x, fx, 1e-6);
  EXPECT_NEAR(finger.transform.translation.y, fy, 1e-6);
  const auto goal = buffer.lookupTransform("env0/base_link", "env0/goal", obs.header.stamp);
  // x2 - gx = 100 (fx - goal_x) px, divided by 200.
  EXPECT_NEAR(obs.state[3], (fx - goal.transform.translation.x) / 2.0, 1e-5);
  EXPECT_NEAR(obs.state[4], (fy - goal.transform.translation.y) / 2.0, 1e-5);
  EXPECT_NEAR(obs.state[1], (ex - goal.transform.translation.x) / 2.0, 1e-5);
  EXPECT_NEAR(obs.state[2], (ey - goal.transform.translation.y) / 2.0, 1e-5);
  const auto elbow = buffer.lookupTransform("env0/base_link", "env0/link2", obs.header.stamp);
  EXPECT_NEAR(elbow.transform.translation.x, ex, 1e-6);
  EXPECT_NEAR(elbow.transform.translation.y, ey, 1e-6);
}

TEST_F(ArmSimTest, ClockAdvancesByDtPerStep) {
  const bamddpg::ArmObservation start = resetWith(1);
  for (uint32_t step = 0; step < 10; ++step) stepWith(step, 0, 0);
  const ros::Time end = start.header.stamp + ros::Duration(1.0);
  ASSERT_TRUE(waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(rec_.mutex);
        return !rec_.clocks.empty() && rec_.clocks.back() == end;
      },
      5))
      << "/clock did not reach 10 steps of 0.1 s after the reset";
  std::lock_guard<std::mutex> lock(rec_.mutex);
  // Between steps the same time is repeated; every change is one step of dt, never backwards.
  std::vector<ros::Time> distinct;
  for (const ros::Time& t : rec_.clocks) {
    if (t < start.header.stamp) continue;
    if (distinct.empty() || t != distinct.back()) {
      if (!distinct.empty()) {
        EXPECT_NEAR((t - distinct.back()).toSec(), 0.1, 1e-6);
      }
      distinct.push_back(t);
    }
  }
  EXPECT_EQ(distinct.size(), 11u);
  EXPECT_EQ(rec_.observations.back().header.stamp, end);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_arm_sim");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
