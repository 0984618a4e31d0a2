#include <gtest/gtest.h>

#include <stdexcept>

#include "bamddpg/envs/torcs/drive_watch.h"

using namespace bamddpg;
using Verdict = DriveWatch::Verdict;

namespace {

DrivePacket packet(uint32_t race, double t, double lap_time, double raced, double last_lap = 0.0) {
  DrivePacket p;
  p.race = race;
  p.sim_time_s = t;
  p.lap_time_s = lap_time;
  p.dist_raced_m = raced;
  p.last_lap_s = last_lap;
  return p;
}

}  // namespace

// The grid does not count; a car that gets less than 2 m further in 5 s is given up, once.
TEST(DriveWatch, GivesUpACarThatGetsNowhereAfterTheStart) {
  DriveWatch watch({5.0, 2.0, 1});
  for (int t = 0; t < 20; ++t) EXPECT_EQ(watch.observe(packet(1, t, t - 20.0, 0.0)), Verdict::kDriving) << t;
  EXPECT_EQ(watch.observe(packet(1, 20, 0.0, 3.0)), Verdict::kDriving);
  // Creeping 0.3 m a second: 1.5 m in the next 5 s.
  for (int k = 1; k < 5; ++k) EXPECT_EQ(watch.observe(packet(1, 20 + k, k, 3.0 + 0.3 * k)), Verdict::kDriving) << k;
  EXPECT_EQ(watch.observe(packet(1, 25, 5.0, 4.5)), Verdict::kGiveUp);
  EXPECT_TRUE(watch.over());
  EXPECT_EQ(watch.observe(packet(1, 40, 20.0, 4.5)), Verdict::kDriving) << "given up once";
}

TEST(DriveWatch, CountsLapsAndEndsAtTheNextRaceAfterThoseAskedFor) {
  DriveWatch watch({30.0, 2.0, 2});
  EXPECT_EQ(watch.observe(packet(4, 0, 0.0, 0.0)), Verdict::kDriving);
  EXPECT_EQ(watch.observe(packet(4, 50, 50.0, 1500.0)), Verdict::kDriving);
  EXPECT_EQ(watch.observe(packet(4, 90, 0.1, 2600.0, 89.9)), Verdict::kLapCompleted);
  EXPECT_EQ(watch.lapsThisRace(), 1);
  EXPECT_EQ(watch.observe(packet(4, 91, 1.1, 2640.0, 89.9)), Verdict::kDriving);
  EXPECT_EQ(watch.observe(packet(5, 92, -1.0, 0.0)), Verdict::kDriving) << "the second race of two";
  EXPECT_EQ(watch.lapsThisRace(), 0);
  EXPECT_EQ(watch.racesDriven(), 2);
  EXPECT_EQ(watch.observe(packet(6, 200, -1.0, 0.0)), Verdict::kRacesDone);
  EXPECT_TRUE(watch.over());
  EXPECT_EQ(watch.lapsThisRace(), 0) << "the last race's: it ended without a lap";
}

TEST(DriveWatch, ZeroMeansNeverAndBadLimitsAreRefused) {
  DriveWatch forever({0.0, 2.0, 0});
  for (uint32_t race = 1; race < 5; ++race) {
    EXPECT_EQ(forever.observe(packet(race, race * 1000.0, 0.0, 0.0)), Verdict::kDriving);
    EXPECT_EQ(forever.observe(packet(race, race * 1000.0 + 900, 900.0, 0.0)), Verdict::kDriving);
  }
  EXPECT_THROW(DriveWatch({-1.0, 2.0, 1}), std::invalid_argument);
  EXPECT_THROW(DriveWatch({30.0, 0.0, 1}), std::invalid_argument);
  EXPECT_THROW(DriveWatch({30.0, 2.0, -1}), std::invalid_argument);
}
