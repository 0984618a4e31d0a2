// One headless TORCS race at a time, a new one for every episode (TORCS cannot restart a race from
// the robot's side). scripts/torcs_race.sh --serve prepares the race files once per TorcsRace and
// stays beside it as the guard that cleans up if this process is killed. A torcs-bin started from
// here loads TORCS once and then, as a race zygote (src/torcs_robot/race_zygote.h), forks each
// race on request. ROS-free, so the in-process environment, the bridge node and the tests start
// races the same way.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "bamddpg/envs/torcs/torcs_launch_spec.h"

namespace bamddpg {

struct TorcsRaceConfig {
  std::string race_script;  // scripts/torcs_race.sh
  std::string driver_dir;   // holds bamddpg_scr.so
  std::string track = "road/aalborg";
  int laps = 1;
  int port = 3001;                // the car's SCR port
  bool sync = true;               // the simulator waits for every answer (training, tests)
  std::string work_dir;           // race files; empty: a temporary directory for this TorcsRace
  std::string borders_file;       // the robot writes the track's borders here (empty: nowhere)
  std::string client_id = "SCR";  // the SCR id the robot answers (TorcsRaceRotation: a random one)
  double identify_s = 60.0;       // a race ends when no client identified within this
  double sync_limit_s = 30.0;     // a sync race ends when an answer takes longer than this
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

  // Ends the race under way, if any, and starts a new one without waiting for it. The first start
  // prepares the race files (tens of milliseconds; TORCS's own set-up, half a second, once per
  // machine) and starts the zygote, which loads for about 0.1 s before its first race. Throws
  // std::runtime_error with the launcher's message when it cannot prepare them (no TORCS, say),
  // or when torcs-bin cannot be started.
  void start();
  // Ends the race at once (SIGKILL: a race keeps nothing worth saving) and waits until it has.
  void stop();
  // Whether the race is starting or running (a race ends on its own after its laps, or when our
  // robot ends it).
  bool running();
  const TorcsRaceConfig& config() const { return config_; }

 private:
  void startLauncher();
  void endLauncher();
  bool launcherRunning();
  void startZygote();
  void endZygote();
  bool zygoteRunning();
  // Takes one answer of the zygote, waiting up to `wait_s` for it; false when none came.
  bool readZygote(double wait_s);

  // Where torcs-bin finds the zygote's socket.
  static constexpr int kZygoteFd = 3;

  TorcsRaceConfig config_;
  pid_t launcher_ = -1;  // torcs_race.sh --serve: the race files and their guard
  int guard_fd_ = -1;    // its standard input, kept open while this TorcsRace lives
  TorcsLaunchSpec spec_;
  std::vector<std::string> environment_;  // the zygote's, built once per launcher
  pid_t zygote_ = -1;
  int zygote_socket_ = -1;
  bool race_requested_ = false;  // a race was asked for and the zygote has not said it ended
};

}  // namespace bamddpg
