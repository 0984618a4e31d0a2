// What a driving node reports of a drive and when it ends it, from each packet's sensors: the
// laps as they complete, a car that gets nowhere, and the races it was asked to drive. ROS-free,
// so the rules are tested on their own; torcs_inference_node logs and acts on what it returns.
#pragma once

#include <cstdint>

namespace bamddpg {

struct DriveWatchConfig {
  double give_up_after_s = 30.0;  // s of simulated time with less than min_progress m further (0: never)
  double min_progress_m = 2.0;    // the evaluations' no-progress distance
  int races = 1;                  // races to drive; the first packet of the next one ends the drive (0: all)
};

// The part of a sensor packet the watch reads.
struct DrivePacket {
  uint32_t race = 0;
  double sim_time_s = 0.0;  // simulated time, running on across races
  double lap_time_s = 0.0;  // curLapTime, negative on the grid before the start signal
  double last_lap_s = 0.0;  // lastLapTime, set as a lap completes
  double dist_raced_m = 0.0;
};

class DriveWatch {
 public:
  enum class Verdict { kDriving, kLapCompleted, kGiveUp, kRacesDone };
  explicit DriveWatch(const DriveWatchConfig& config);
  // The packet's verdict. kGiveUp and kRacesDone come once; after them over() holds and every
  // packet is kDriving.
  Verdict observe(const DrivePacket& packet);
  const DriveWatchConfig& config() const { return config_; }
  int lapsThisRace() const { return laps_; }  // after kRacesDone: the last race's
  int racesDriven() const { return races_; }
  bool over() const { return over_; }

 private:
  DriveWatchConfig config_;
  bool started_ = false;
  bool over_ = false;
  uint32_t race_ = 0;
  int races_ = 0;  // races begun
  int laps_ = 0;
  double last_lap_s_ = 0.0;
  double furthest_m_ = 0.0;     // the furthest distRaced of this race so far ...
  double furthest_at_s_ = 0.0;  // ... and when it was reached
};

}  // namespace bamddpg
