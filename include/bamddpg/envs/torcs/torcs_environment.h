// The real TORCS as an Environment: each episode is one headless race (TorcsRace), driven over
// the SCR protocol in this process; observation, reward eq. 14 and episode end as in TorcsTask.
// ROS-free, so in-process training and the tests use the real simulator.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bamddpg/envs/environment.h"
#include "bamddpg/envs/torcs/scr_client.h"
#include "bamddpg/envs/torcs/torcs_race_rotation.h"
#include "bamddpg/envs/torcs/torcs_task.h"

namespace bamddpg {

struct TorcsEnvironmentConfig {
  TorcsRaceConfig race;
  TorcsTaskConfig task;
  double step_timeout_s = 10.0;  // a simulator silent this long is taken for dead
  // A second port for a spare race: while an episode runs, the next episode's TORCS starts and
  // loads there, so a reset only identifies with it (starting TORCS costs more than most
  // training episodes). 0: no spare, each reset starts its race.
  int spare_port = 0;
  // Training on several tracks: episode n of this environment races on track_rotation[n % size]
  // (race.track is its first). Empty: every episode on race.track.
  std::vector<std::string> track_rotation;
  void validate() const;
};

class TorcsEnvironment : public Environment {
 public:
  explicit TorcsEnvironment(const TorcsEnvironmentConfig& config);

  int stateSize() const override { return config_.task.stateSize(); }
  int actionSize() const override { return kTorcsActionSize; }
  // Ends any race under way and starts a new one (TORCS's start is the same every time: the seed
  // is not used). Throws std::runtime_error when TORCS does not start or identify in 3 attempts.
  void reset(uint64_t episode_seed, Scalar* state) override;
  StepResult step(const Scalar* action, Scalar* next_state) override;
  bool waitsOnASimulator() const override { return true; }
  // The episodes from the next reset on race on `track` (a lap check's several tracks; without
  // a track_rotation, which sets each episode's).
  void setTrack(const std::string& track) { races_.setTrack(track); }

  const ScrSensors& sensors() const { return task_.sensors(); }
  TorcsEpisodeEnd lastEnd() const { return task_.end(); }
  int laps() const { return task_.laps(); }
  // The track of the race being driven (or last driven).
  const std::string& track() const { return races_.config().track; }
  const TorcsTask& task() const { return task_; }

 private:
  // Identifies with the active race (started beforehand) and takes its first packet; the reason
  // on failure, empty on success.
  std::string joinRace();

  TorcsEnvironmentConfig config_;
  TorcsRaceRotation races_;
  TorcsTask task_;
  ScrSensors packet_;
  size_t episodes_ = 0;  // resets so far: the place in track_rotation
};

}  // namespace bamddpg
