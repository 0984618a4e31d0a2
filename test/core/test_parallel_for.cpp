#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bamddpg/util/parallel_for.h"

using bamddpg::ParallelFor;

TEST(ParallelFor, RunsEveryIndexExactlyOnceInEveryRun) {
  ParallelFor team(2);
  EXPECT_EQ(team.helpers(), 2);
  // Many short runs back to back: a helper that wakes late must not take an index of a later run.
  for (int run = 0; run < 2000; ++run) {
    const int n = 1 + run % 13;
    std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
    for (auto& h : hits) h = 0;
    team.run(n, [&](int i) { ++hits[static_cast<size_t>(i)]; });
    for (int i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<size_t>(i)].load(), 1) << "run " << run << " index " << i;
  }
}

TEST(ParallelFor, HelpersShareTheWork) {
  ParallelFor team(1);
  std::vector<std::thread::id> who(64);
  // Slow bodies give the helper time to wake up and take some of them.
  team.run(64, [&](int i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    who[static_cast<size_t>(i)] = std::this_thread::get_id();
  });
  int by_caller = 0;
  for (const auto& id : who) by_caller += id == std::this_thread::get_id() ? 1 : 0;
  EXPECT_GT(by_caller, 0);
  EXPECT_LT(by_caller, 64) << "the helper never took an index";
}

TEST(ParallelFor, WithoutHelpersTheCallerRunsEverything) {
  ParallelFor team(0);
  std::vector<int> order;
  team.run(5, [&](int i) { order.push_back(i); });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  team.run(0, [&](int) { FAIL() << "no index to run"; });
}

TEST(ParallelFor, RethrowsABodysExceptionAfterTheOtherIndicesRan) {
  ParallelFor team(1);
  std::atomic<int> ran{0};
  EXPECT_THROW(team.run(20,
                        [&](int i) {
                          ++ran;
                          if (i == 7) throw std::runtime_error("index 7 failed");
                        }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 20);
  // The error was consumed: the next run is clean.
  team.run(3, [&](int) { ++ran; });
  EXPECT_EQ(ran.load(), 23);
}

TEST(ParallelFor, RejectsNegativeHelpers) { EXPECT_THROW(ParallelFor{-1}, std::invalid_argument); }
