#include "bamddpg/envs/torcs/drive_watch.h"

#include <stdexcept>

namespace bamddpg {

DriveWatch::DriveWatch(const DriveWatchConfig& config) : config_(config) {
  if (!(config.give_up_after_s >= 0.0) || !(config.min_progress_m > 0.0) || config.races < 0) {
    throw std::invalid_argument("drive watch: give_up_after must be >= 0, min_progress > 0 and races >= 0");
  }
}

DriveWatch::Verdict DriveWatch::observe(const DrivePacket& p) {
  if (over_) return Verdict::kDriving;
  if (!started_ || p.race != race_) {
    if (started_ && config_.races > 0 && races_ >= config_.races) {
      over_ = true;
      return Verdict::kRacesDone;
    }
    started_ = true;
    race_ = p.race;
    ++races_;
    laps_ = 0;
    last_lap_s_ = p.last_lap_s;
    furthest_m_ = p.dist_raced_m;
    furthest_at_s_ = p.sim_time_s;
    return Verdict::kDriving;
  }
  Verdict verdict = Verdict::kDriving;
  if (p.last_lap_s != last_lap_s_) {
    last_lap_s_ = p.last_lap_s;
    ++laps_;
    verdict = Verdict::kLapCompleted;
  }
  // The grid before the start signal is not a car that gets nowhere.
  if (p.lap_time_s < 0.0 || p.dist_raced_m >= furthest_m_ + config_.min_progress_m) {
    furthest_m_ = p.dist_raced_m;
    furthest_at_s_ = p.sim_time_s;
  } else if (config_.give_up_after_s > 0.0 && p.sim_time_s - furthest_at_s_ >= config_.give_up_after_s) {
    over_ = true;
    return Verdict::kGiveUp;
  }
  return verdict;
}

}  // namespace bamddpg
