// UpdateScheduler on its own: one member's updates in order, different members side by side, an
// update's exception back at the member's wait, and workers that yield to the threads the
// training waits on.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "bamddpg/learning/update_scheduler.h"

using bamddpg::UpdateScheduler;

TEST(UpdateScheduler, OneMembersUpdatesRunInTheOrderSubmitted) {
  std::mutex mutex;
  std::vector<int> order;
  std::vector<int> staged(3 * 2, -1);  // member * depth + slot: the number staged there
  UpdateScheduler scheduler(2, 3, 2, [&](int member, int slot, int) {
    std::lock_guard<std::mutex> lock(mutex);
    if (member == 1) order.push_back(staged[static_cast<size_t>(member * 2 + slot)]);
  });
  for (int n = 0; n < 50; ++n) {
    for (int member = 0; member < 3; ++member) {
      const int slot = scheduler.acquireSlot(member);
      staged[static_cast<size_t>(member * 2 + slot)] = n;
      scheduler.submit(member);
    }
  }
  scheduler.waitAll();
  ASSERT_EQ(order.size(), 50u);
  for (int n = 0; n < 50; ++n) EXPECT_EQ(order[static_cast<size_t>(n)], n);
}

TEST(UpdateScheduler, AnUpdatesExceptionComesBackAtItsMembersWait) {
  UpdateScheduler scheduler(2, 2, 1, [](int member, int, int) {
    if (member == 0) throw std::runtime_error("critic loss is NaN");
  });
  scheduler.acquireSlot(0);
  scheduler.submit(0);
  scheduler.acquireSlot(1);
  scheduler.submit(1);
  EXPECT_NO_THROW(scheduler.waitMember(1));
  EXPECT_THROW(scheduler.waitMember(0), std::runtime_error);
}

TEST(UpdateScheduler, WorkersRunAtTheirNiceValue) {
  std::atomic<int> seen_nice{-100};
  const int own_nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
  UpdateScheduler scheduler(
      1, 1, 1, [&](int, int, int) { seen_nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())); });
  scheduler.acquireSlot(0);
  scheduler.submit(0);
  scheduler.waitAll();
  EXPECT_EQ(seen_nice.load(), std::min(own_nice + UpdateScheduler::kWorkerNice, 19));
  EXPECT_EQ(UpdateScheduler::workerNice(0), 10);
  EXPECT_EQ(UpdateScheduler::workerNice(15), 19);
  // The caller's own priority is left as it was.
  EXPECT_EQ(::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())), own_nice);
}
