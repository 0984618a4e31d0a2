#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "bamddpg/learning/central_replay.h"

using namespace bamddpg;

namespace {
// Transition k: s = [k, k], a = [-k], r = 10k, s' = [k+1, k+1], terminal for odd k.
template <typename Store>
void storeNumbered(Store& store, int k) {
  const float s[2] = {float(k), float(k)};
  const float a[1] = {-float(k)};
  const float s2[2] = {float(k + 1), float(k + 1)};
  const TransitionView t{s, a, 10.0f * k, s2, k % 2 == 1};
  if constexpr (std::is_same_v<Store, ReplayBuffer>) {
    store.add(t);
  } else {
    store.store(t);
  }
}
}  // namespace

TEST(ReplayBuffer, StoresRecordsAndWrapsOverTheOldest) {
  ReplayBuffer buffer(3, 2, 1);
  for (int k = 0; k < 5; ++k) storeNumbered(buffer, k);
  EXPECT_EQ(buffer.size(), 3);
  EXPECT_TRUE(buffer.full());
  EXPECT_EQ(buffer.nextSlot(), 2);
  // Slots 0 and 1 were overwritten by transitions 3 and 4; slot 2 still holds transition 2.
  const int expected[3] = {3, 4, 2};
  for (Index slot = 0; slot < 3; ++slot) {
    const int k = expected[slot];
    EXPECT_EQ(buffer.state(slot)[1], float(k));
    EXPECT_EQ(buffer.action(slot)[0], -float(k));
    EXPECT_EQ(buffer.reward(slot), 10.0f * k);
    EXPECT_EQ(buffer.nextState(slot)[0], float(k + 1));
    EXPECT_EQ(buffer.terminal(slot), k % 2 == 1);
  }
}

TEST(ReplayBuffer, RefusesNonFiniteValuesAndKeepsItsContents) {
  ReplayBuffer buffer(4, 2, 1);
  storeNumbered(buffer, 1);
  const float s[2] = {0.0f, std::numeric_limits<float>::quiet_NaN()};
  const float a[1] = {0.0f};
  EXPECT_THROW(buffer.add(TransitionView{s, a, 0.0f, s, false}), std::invalid_argument);
  const float ok[2] = {0.0f, 0.0f};
  EXPECT_THROW(buffer.add(TransitionView{ok, a, std::numeric_limits<float>::infinity(), ok, false}),
               std::invalid_argument);
  EXPECT_EQ(buffer.size(), 1);
  EXPECT_EQ(buffer.nextSlot(), 1);
}

// n_step: a record knows how many rewards it sums, and whether the last of them ended the episode.
TEST(ReplayBuffer, KeepsATransitionsStepCountBesideItsEnd) {
  ReplayBuffer buffer(4, 1, 1);
  const float s[1] = {1.0f}, a[1] = {0.5f}, s2[1] = {2.0f};
  buffer.add(TransitionView{s, a, 1.0f, s2, false, 3});
  buffer.add(TransitionView{s, a, 1.0f, s2, true, 2});
  buffer.add(TransitionView{s, a, 1.0f, s2, true});
  EXPECT_EQ(buffer.steps(0), 3);
  EXPECT_FALSE(buffer.terminal(0));
  EXPECT_EQ(buffer.steps(1), 2);
  EXPECT_TRUE(buffer.terminal(1));
  EXPECT_EQ(buffer.steps(2), 1);
  EXPECT_TRUE(buffer.terminal(2));
  try {
    buffer.add(TransitionView{s, a, 1.0f, s2, false, 0});
    ADD_FAILURE() << "a transition of no step was stored";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "replay buffer: refused a transition of 0 steps");
  }
  EXPECT_EQ(buffer.size(), 3);
}

TEST(ReplayBuffer, RejectsInvalidSizes) {
  EXPECT_THROW(ReplayBuffer(0, 2, 1), std::invalid_argument);
  EXPECT_THROW(ReplayBuffer(5, 0, 1), std::invalid_argument);
  EXPECT_THROW(ReplayBuffer(5, 2, 0), std::invalid_argument);
  ReplayConfig config;
  config.capacity = 0;
  EXPECT_THROW(CentralReplay(config, 2, 1, 3, 1), std::invalid_argument);
}

TEST(CentralReplay, FullRatioSamplesEveryStoredSlotUniformly) {
  ReplayConfig config;
  config.capacity = 50;
  config.subsample_ratio = 1.0;
  CentralReplay replay(config, 2, 1, 1, 5);
  for (int k = 0; k < 120; ++k) storeNumbered(replay, k);
  Rng rng(9);
  std::vector<int> counts(50, 0);
  const int draws = 200000;
  std::vector<Index> slots(1000);
  for (int round = 0; round < draws / 1000; ++round) {
    replay.sampler().sample(0, rng, 1000, slots.data());
    for (Index slot : slots) ++counts[static_cast<size_t>(slot)];
  }
  // Chi-square with 49 degrees of freedom: its 99.99th percentile is about 95.
  double chi2 = 0.0;
  const double expected = draws / 50.0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 95.0);
  for (int c : counts) EXPECT_GT(c, 0);
}

TEST(CentralReplay, StoreKeepsBufferAndSubsamplesInStep) {
  ReplayConfig config;
  config.capacity = 10;
  config.subsample_ratio = 0.3;
  CentralReplay replay(config, 1, 1, 2, 3);
  const float s[1] = {0.0f}, a[1] = {0.0f};
  for (int k = 0; k < 25; ++k) {
    replay.store(TransitionView{s, a, float(k), s, false});
    EXPECT_EQ(replay.sampler().stored(), replay.size());
    EXPECT_EQ(static_cast<Index>(replay.sampler().subsample(0).size()), replay.sampler().subsampleSize(replay.size()));
  }
  EXPECT_EQ(replay.sampler().subsample(1).size(), 3u);
}
