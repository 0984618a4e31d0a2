// The server end of the SCR protocol for one car, inside TORCS: a UDP socket on its own port,
// identification, one sensor packet per simulation step and the client's answer.
#pragma once

#include <netinet/in.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <string>

#include "bamddpg/envs/torcs/scr_protocol.h"

namespace bamddpg {
namespace torcs_robot {

// Read from the environment of torcs-bin (the race launcher sets them), with these defaults:
//   BAMDDPG_SCR_ADDRESS   127.0.0.1   address to bind (0.0.0.0 for remote clients)
//   BAMDDPG_SCR_PORT      3001        port of car 0; car k uses port + k
//   BAMDDPG_SCR_ID        SCR         the id a client's init must start with
//   BAMDDPG_SCR_TIMEOUT_MS 10         answer window per step, like the reference server
//   BAMDDPG_SCR_SYNC      0           1: wait for every answer (training, deterministic tests)
//   BAMDDPG_SCR_SYNC_LIMIT_S 30       even in sync mode, give up on an answer after this
//   BAMDDPG_SCR_IDENTIFY_S 60         how long the first step waits for a client
// A value that is not a number in its range is an error naming the variable (thrown).
struct ScrServerConfig {
  std::string address = "127.0.0.1";
  int port = 3001;
  std::string id = "SCR";
  double timeout_s = 0.010;
  bool sync = false;
  double sync_limit_s = 30.0;
  double identify_s = 60.0;
  static ScrServerConfig fromEnvironment(int car_index);
};

class ScrServer {
 public:
  explicit ScrServer(const ScrServerConfig& config);
  ~ScrServer();
  ScrServer(const ScrServer&) = delete;
  ScrServer& operator=(const ScrServer&) = delete;

  // Waits for a client's init (answering ***identified***); false after identify_s without one.
  bool waitForClient();
  bool identified() const { return identified_; }
  // Sends the sensors and waits for the answer within the window (or, in sync mode, until it
  // comes). Returns true and fills `command` when an answer arrived in time; false keeps the
  // previous command (a time-out). A client's new init is answered and identifies it again.
  bool exchange(const ScrSensors& sensors, ScrCommand& command);
  // Sends the sensors without waiting (a tick the client's last command holds for) and returns
  // the packet as sent.
  std::string send(const ScrSensors& sensors);
  void sendRestart();
  void sendShutdown();
  const std::array<double, kScrTrackSensors>& trackAngles() const { return angles_; }
  uint64_t timeouts() const { return timeouts_; }
  uint64_t badPackets() const { return bad_packets_; }
  // Inits from another socket while the client is alive: ignored.
  uint64_t foreignInits() const { return foreign_inits_; }
  // A client silent this long (or past the sync limit) may be replaced by a new one.
  static constexpr double kTakeoverSilenceS = 2.0;

 private:
  enum class Received { kNothing, kInit, kCommand, kOther };
  Received receive(double timeout_s, ScrCommand& command);
  void sendText(const std::string& text);

  ScrServerConfig config_;
  int socket_ = -1;
  sockaddr_in client_{};
  bool identified_ = false;
  bool client_silent_ = false;
  std::chrono::steady_clock::time_point last_heard_;  // the client's latest packet
  std::array<double, kScrTrackSensors> angles_ = defaultScrTrackAngles();
  uint64_t timeouts_ = 0;
  uint64_t bad_packets_ = 0;
  uint64_t foreign_inits_ = 0;
};

}  // namespace torcs_robot
}  // namespace bamddpg
