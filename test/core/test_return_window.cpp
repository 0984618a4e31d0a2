// n-step returns: ReturnWindow folds an episode's steps into transitions of n rewards, and the
// steps its end leaves short into shorter ones.
#include <gtest/gtest.h>

#include <stdexcept>

#include "bamddpg/learning/return_window.h"

using namespace bamddpg;

namespace {
// Step k: s = [k], a = [-k].
void addStep(ReturnWindow& window, int k, double reward) {
  const Scalar s[1] = {Scalar(k)}, a[1] = {-Scalar(k)};
  window.add(s, a, reward);
}
}  // namespace

TEST(ReturnWindow, ThreeRewardsMakeATransitionToTheStateThreeStepsOn) {
  ReturnWindow window(3, 0.5, 1, 1);
  const Scalar s3[1] = {3.0f};
  EXPECT_FALSE(window.completesWithNextStep());
  addStep(window, 0, 1.0);
  addStep(window, 1, 2.0);
  EXPECT_TRUE(window.completesWithNextStep());
  addStep(window, 2, 4.0);
  ASSERT_TRUE(window.full());
  const TransitionView t = window.takeOldest(s3, false);
  EXPECT_EQ(t.state[0], 0.0f);
  EXPECT_EQ(t.action[0], -0.0f);
  EXPECT_EQ(t.reward, 1.0f + 0.5f * 2.0f + 0.25f * 4.0f);
  EXPECT_EQ(t.next_state, s3);
  EXPECT_EQ(t.steps, 3);
  EXPECT_FALSE(t.terminal);
  EXPECT_EQ(window.pending(), 2);
}

TEST(ReturnWindow, AnEpisodesEndLeavesShorterReturnsThatKeepItsTerminalFlag) {
  ReturnWindow window(3, 0.5, 1, 1);
  const Scalar end[1] = {9.0f};
  addStep(window, 0, 1.0);
  addStep(window, 1, 2.0);
  addStep(window, 2, 4.0);
  window.takeOldest(end, true);
  const TransitionView second = window.takeOldest(end, true);
  EXPECT_EQ(second.state[0], 1.0f);
  EXPECT_EQ(second.reward, 2.0f + 0.5f * 4.0f);
  EXPECT_EQ(second.steps, 2);
  EXPECT_TRUE(second.terminal);
  const TransitionView last = window.takeOldest(end, true);
  EXPECT_EQ(last.state[0], 2.0f);
  EXPECT_EQ(last.reward, 4.0f);
  EXPECT_EQ(last.steps, 1);
  EXPECT_EQ(window.pending(), 0);
  EXPECT_THROW(window.takeOldest(end, true), std::logic_error);
}

TEST(ReturnWindow, OneStepGivesTheStepsOwnRewardBitForBit) {
  ReturnWindow window(1, 0.99, 1, 1);
  const Scalar s1[1] = {1.0f};
  const Scalar reward = 0.1f;  // not a binary fraction: a sum that rounded would show
  EXPECT_TRUE(window.completesWithNextStep());
  addStep(window, 0, reward);
  const TransitionView t = window.takeOldest(s1, false);
  EXPECT_EQ(t.reward, reward);
  EXPECT_EQ(t.steps, 1);
}

TEST(ReturnWindow, TheRingWrapsAcrossEpisodesAndRefusesMisuse) {
  ReturnWindow window(2, 1.0, 1, 1);
  const Scalar end[1] = {0.0f};
  for (int k = 0; k < 5; ++k) {
    addStep(window, k, 1.0);
    if (window.full()) {
      EXPECT_EQ(window.takeOldest(end, false).state[0], Scalar(k - 1));
    }
  }
  addStep(window, 5, 1.0);
  EXPECT_THROW(addStep(window, 6, 1.0), std::logic_error);
  window.clear();
  EXPECT_EQ(window.pending(), 0);
  EXPECT_THROW(ReturnWindow(0, 0.9, 1, 1), std::invalid_argument);
  EXPECT_THROW(ReturnWindow(3, 1.5, 1, 1), std::invalid_argument);
}
