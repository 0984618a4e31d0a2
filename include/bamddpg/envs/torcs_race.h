// One headless TORCS race as a child process: scripts/torcs_race.sh with our bamddpg_scr robot,
// started again for every episode (TORCS cannot restart a race from the robot's side). ROS-free,
// so the in-process environment, the bridge node and the tests start races the same way.
#pragma once

#include <sys/types.h>

#include <string>

namespace bamddpg {

struct TorcsRaceConfig {
  std::string race_script;   // scripts/torcs_race.sh
  std::string driver_dir;    // holds bamddpg_scr.so
  std::string track = "road/aalborg";
  int laps = 1;
  int port = 3001;           // the car's SCR port
  bool sync = true;          // the simulator waits for every answer (training, tests)
  std::string work_dir;      // race files; empty: a fresh temporary directory per race
  std::string borders_file;  // the robot writes the track's borders here (empty: nowhere)
  // Throws std::invalid_argument naming the field (a missing script or robot module included).
  void validate() const;
};

// Where Debian's TORCS keeps its tracks (the launcher reads the same place).
constexpr const char* kTorcsTrackDir = "/usr/share/games/torcs/tracks";
// Whether `track` ("road/aalborg") is an installed track: a category and a name, nothing that
// leaves the track directory. A race for any other track could only fail after its start.
bool torcsTrackInstalled(const std::string& track, const std::string& track_dir = kTorcsTrackDir);

class TorcsRace {
 public:
  explicit TorcsRace(const TorcsRaceConfig& config);
  ~TorcsRace();
  TorcsRace(const TorcsRace&) = delete;
  TorcsRace& operator=(const TorcsRace&) = delete;

  // Ends the race under way, if any, and launches a new one. Throws std::runtime_error when the
  // launcher cannot be started.
  void start();
  // Ends the race: SIGTERM lets the launcher take its torcs-bin down (SIGINT may be ignored in a
  // background job), SIGKILL if it has not ended within 10 s. Never leaves a process behind.
  void stop();
  // Whether the launcher is still running (a race ends on its own after its laps).
  bool running();
  const TorcsRaceConfig& config() const { return config_; }

 private:
  TorcsRaceConfig config_;
  pid_t launcher_ = -1;
};

}  // namespace bamddpg
