#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bamddpg/util/lockstep_threads.h"

using bamddpg::LockstepThreads;

TEST(LockstepThreads, RunsEveryIndexOnceOnItsOwnThreadInEveryRun) {
  LockstepThreads team(3);
  ASSERT_EQ(team.size(), 3);
  std::vector<std::thread::id> first(3);
  for (int run = 0; run < 2000; ++run) {
    std::vector<std::atomic<int>> hits(3);
    std::vector<std::thread::id> who(3);
    team.run([&](int k) {
      ++hits[static_cast<size_t>(k)];
      who[static_cast<size_t>(k)] = std::this_thread::get_id();
    });
    for (int k = 0; k < 3; ++k) ASSERT_EQ(hits[static_cast<size_t>(k)].load(), 1) << "run " << run << " index " << k;
    if (run == 0) first = who;
    ASSERT_EQ(who, first) << "an index moved to another thread in run " << run;
  }
  EXPECT_EQ(first[0], std::this_thread::get_id());
  EXPECT_EQ(std::set<std::thread::id>(first.begin(), first.end()).size(), 3u);
}

TEST(LockstepThreads, WaitingBodiesOverlap) {
  LockstepThreads team(3);
  const auto start = std::chrono::steady_clock::now();
  for (int run = 0; run < 10; ++run) team.run([](int) { std::this_thread::sleep_for(std::chrono::milliseconds(20)); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // One after the other they would take 0.6 s; side by side 0.2 s plus wake-ups.
  EXPECT_LT(seconds, 0.5);
}

TEST(LockstepThreads, RethrowsTheLowestFailingIndexAfterAllFinished) {
  LockstepThreads team(3);
  std::atomic<int> finished{0};
  try {
    team.run([&](int k) {
      if (k == 2) throw std::runtime_error("two");
      if (k == 1) {
        std::this_thread::sleep_for(std::chrono::milliseconds(30));  // thrown after index 2's
        ++finished;
        throw std::runtime_error("one");
      }
      ++finished;
    });
    FAIL() << "nothing was rethrown";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "one");
  }
  EXPECT_EQ(finished.load(), 2) << "indices 0 and 1 ran to their end";
  // The next run starts clean.
  std::atomic<int> hits{0};
  team.run([&](int) { ++hits; });
  EXPECT_EQ(hits.load(), 3);
}

TEST(LockstepThreads, OneIndexRunsOnTheCaller) {
  LockstepThreads team(1);
  std::thread::id who;
  team.run([&](int) { who = std::this_thread::get_id(); });
  EXPECT_EQ(who, std::this_thread::get_id());
  EXPECT_THROW(LockstepThreads(0), std::invalid_argument);
}
