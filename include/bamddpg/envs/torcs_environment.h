// The real TORCS as an Environment: each episode is one headless race (scripts/torcs_race.sh with
// our bamddpg_scr robot), driven over the SCR protocol; observation, reward eq. 14 and episode
// end as in torcs_task.h. ROS-free, so in-process training and the tests use the real simulator.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>

#include "bamddpg/envs/environment.h"
#include "bamddpg/envs/scr_client.h"
#include "bamddpg/envs/torcs_task.h"

namespace bamddpg {

struct TorcsEnvironmentConfig {
  std::string race_script;   // scripts/torcs_race.sh
  std::string driver_dir;    // holds bamddpg_scr.so
  std::string track = "road/aalborg";
  int laps = 1;
  int port = 3001;
  bool sync = true;          // training: the simulator waits for every answer
  double step_timeout_s = 10.0;
  std::string work_dir;      // race files; empty: a fresh temporary directory per race
  TorcsRewardConfig reward;
  TorcsEpisodeConfig episode;
  void validate() const;
};

class TorcsEnvironment : public Environment {
 public:
  explicit TorcsEnvironment(const TorcsEnvironmentConfig& config);
  ~TorcsEnvironment() override;

  int stateSize() const override { return kTorcsStateSize; }
  int actionSize() const override { return kTorcsActionSize; }
  // Ends any race under way and starts a new one (TORCS's start is the same every time: the seed
  // is not used). Throws std::runtime_error when TORCS does not start or identify.
  void reset(uint64_t episode_seed, Scalar* state) override;
  StepResult step(const Scalar* action, Scalar* next_state) override;

  const ScrSensors& sensors() const { return sensors_; }
  TorcsEpisodeEnd lastEnd() const { return end_; }
  const ScrClientCounters& counters() const { return client_->counters(); }
  int laps() const { return judge_.laps(); }

 private:
  void endRace();

  TorcsEnvironmentConfig config_;
  std::unique_ptr<ScrClient> client_;
  TorcsEpisodeJudge judge_;
  ScrSensors sensors_;
  TorcsEpisodeEnd end_ = TorcsEpisodeEnd::kRunning;
  pid_t race_ = -1;
};

}  // namespace bamddpg
