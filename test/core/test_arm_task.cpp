#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bamddpg/envs/arm/arm_task.h"

using namespace bamddpg;

namespace {

const std::string kUrdf = BAMDDPG_TEST_ARM_URDF;

ArmTask makeTask() { return ArmTask(armGeometryFromUrdfFile(kUrdf), ArmTaskConfig{}); }

std::string chain(const std::string& joint2_type, const std::string& finger_joint) {
  return "<robot name='r'><link name='base'/><link name='l1'/><link name='l2'/><link name='tip'/>"
         "<joint name='j1' type='continuous'><parent link='base'/><child link='l1'/><axis xyz='0 0 1'/></joint>"
         "<joint name='j2' type='" +
         joint2_type +
         "'><parent link='l1'/><child link='l2'/>"
         "<origin xyz='0.6 0.8 0'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>" +
         finger_joint + "</robot>";
}

const std::string kFinger =
    "<joint name='jf' type='fixed'><parent link='l2'/><child link='tip'/><origin xyz='2 0 0'/></joint>";

}  // namespace

TEST(ArmGeometry, ReadsLinkLengthsAndFramesFromTheProjectUrdf) {
  const ArmGeometry g = armGeometryFromUrdfFile(kUrdf);
  EXPECT_DOUBLE_EQ(g.link1_length, 1.0);
  EXPECT_DOUBLE_EQ(g.link2_length, 1.0);
  EXPECT_EQ(g.shoulder.name, "shoulder");
  EXPECT_EQ(g.elbow.name, "elbow");
  EXPECT_TRUE(g.shoulder.continuous);
  EXPECT_EQ(g.base_frame, "base_link");
  EXPECT_EQ(g.finger_frame, "finger");
}

TEST(ArmGeometry, ReadsOffsetsAndLimitsOfAnyPlanarChain) {
  const ArmGeometry g = armGeometryFromUrdf(chain("revolute", kFinger));
  EXPECT_DOUBLE_EQ(g.link1_length, 1.0);  // hypot(0.6, 0.8)
  EXPECT_DOUBLE_EQ(g.link2_length, 2.0);
  EXPECT_FALSE(g.elbow.continuous);
  EXPECT_DOUBLE_EQ(g.elbow.lower, -1.0);
  EXPECT_DOUBLE_EQ(g.elbow.upper, 1.0);
}

TEST(ArmGeometry, RejectsMissingOrMalformedDescriptions) {
  EXPECT_THROW(armGeometryFromUrdfFile("/nonexistent/arm.urdf"), ArmModelError);
  EXPECT_THROW(armGeometryFromUrdf(""), ArmModelError);
  EXPECT_THROW(armGeometryFromUrdf("<robot name='r'><link name='a'>"), ArmModelError);
  EXPECT_THROW(armGeometryFromUrdf(chain("prismatic", kFinger)), ArmModelError);
  EXPECT_THROW(armGeometryFromUrdf(chain("continuous", "")), ArmModelError);
  try {
    armGeometryFromUrdf(chain("prismatic", kFinger));
  } catch (const ArmModelError& e) {
    EXPECT_NE(std::string(e.what()).find("j2"), std::string::npos) << e.what();
  }
}

TEST(ArmTask, ObservationAndRewardAtAHandComputedPose) {
  ArmTask task = makeTask();
  float s[7];
  // Both links along +x: elbow (300, 200), finger (400, 200); goal (300, 200) is 100 px away.
  task.resetTo(300, 200, 0, 0, s);
  const float expected[7] = {0, 0, 0, 0.5f, 0, -0.5f, 0};
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(s[i], expected[i], 1e-6) << i;
  const float still[2] = {0, 0};
  const StepResult r = task.step(still, s);
  EXPECT_NEAR(r.reward, -0.5, 1e-6);
  EXPECT_FALSE(r.done());

  // Elbow bent by 90 degrees: finger (300, 300), still 100 px from the goal.
  task.resetTo(300, 200, 0, M_PI / 2, s);
  EXPECT_NEAR(task.fingerPosition()[0], 300, 1e-9);
  EXPECT_NEAR(task.fingerPosition()[1], 300, 1e-9);
  EXPECT_NEAR(s[3], 0.0f, 1e-6);
  EXPECT_NEAR(s[4], 0.5f, 1e-6);
}

TEST(ArmTask, HoldingTheGoalPaysOneAStepThenTheBonusAndEnds) {
  ArmTask task = makeTask();
  float s[7];
  task.resetTo(395, 200, 0, 0, s);  // finger 5 px from the goal
  const float still[2] = {0, 0};
  for (int step = 1; step <= 50; ++step) {
    const StepResult r = task.step(still, s);
    ASSERT_NEAR(r.reward, 1.0 - 5.0 / 200.0, 1e-6) << step;
    ASSERT_FALSE(r.done()) << step;
    ASSERT_EQ(s[0], 1.0f);
  }
  const StepResult last = task.step(still, s);  // the counter now exceeds 50
  EXPECT_NEAR(last.reward, 11.0 - 5.0 / 200.0, 1e-6);
  EXPECT_TRUE(last.terminal);
  EXPECT_TRUE(last.success);
  EXPECT_FALSE(last.truncated);
}

TEST(ArmTask, LeavingTheGoalResetsTheCounter) {
  ArmTask task = makeTask();
  float s[7];
  task.resetTo(399, 200, 0, 0, s);
  const float still[2] = {0, 0};
  task.step(still, s);
  task.step(still, s);
  EXPECT_EQ(task.onGoalCounter(), 2);
  const float away[2] = {1, 0};  // 0.1 rad turns the finger about 20 px off
  task.step(away, s);
  EXPECT_EQ(task.onGoalCounter(), 0);
  EXPECT_EQ(s[0], 0.0f);
}

TEST(ArmTask, EndsByTimeLimitAfter200Steps) {
  ArmTask task = makeTask();
  float s[7];
  task.resetTo(100, 100, 0, 0, s);
  const float still[2] = {0, 0};
  for (int step = 1; step < 200; ++step) ASSERT_FALSE(task.step(still, s).done()) << step;
  const StepResult r = task.step(still, s);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminal);
}

TEST(ArmTask, ClipsActionsAndWrapsAngles) {
  ArmTask task = makeTask();
  float s[7];
  task.resetTo(200, 200, 2 * M_PI - 0.05, 0, s);
  const float big[2] = {5, -3};
  task.step(big, s);
  EXPECT_NEAR(task.jointAngles()[0], 0.05, 1e-9);
  EXPECT_NEAR(task.jointAngles()[1], 2 * M_PI - 0.1, 1e-9);
  const float nan[2] = {std::numeric_limits<float>::quiet_NaN(), 0};
  EXPECT_THROW(task.step(nan, s), std::invalid_argument);
}

TEST(ArmTask, EpisodeSeedsAreReproducibleAndGoalsInRange) {
  ArmTask a = makeTask(), b = makeTask();
  float sa[7], sb[7];
  for (uint64_t seed = 0; seed < 200; ++seed) {
    a.reset(seed, sa);
    b.reset(seed, sb);
    for (int i = 0; i < 7; ++i) ASSERT_EQ(sa[i], sb[i]);
    ASSERT_GE(a.goal()[0], 100.0);
    ASSERT_LE(a.goal()[1], 300.0);
  }
  a.reset(1, sa);
  b.reset(2, sb);
  EXPECT_NE(sa[1], sb[1]);
}
