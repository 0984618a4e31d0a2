// The client end of the SCR UDP protocol: identifies with a server, receives its sensor packets
// and answers with commands. ROS-free, so the TORCS bridge node and the tests share it.
//
// Only packets from the server's address and port are taken; anything else, and every packet that
// does not parse, is counted and skipped, so a misbehaving network never reaches the caller.
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <string>

#include "bamddpg/envs/torcs/scr_protocol.h"

namespace bamddpg {

struct ScrClientConfig {
  std::string server_address = "127.0.0.1";  // numeric IPv4
  int server_port = 3001;                    // 3001 + car index
  std::string id = "SCR";
  std::array<double, kScrTrackSensors> track_angles = defaultScrTrackAngles();
  double identify_resend_s = 1.0;  // the init is sent again this often until identified
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

struct ScrClientCounters {
  uint64_t sensor_packets = 0;
  uint64_t bad_packets = 0;      // did not parse (garbage, truncated, oversized, missing sensors)
  uint64_t foreign_packets = 0;  // from another address or port than the server's
  uint64_t timeouts = 0;         // receive() calls that ended without a message
  uint64_t identifications = 0;
  uint64_t restarts = 0;
  uint64_t shutdowns = 0;
};

enum class ScrClientEvent { kSensors, kRestart, kShutdown, kTimeout };

class ScrClient {
 public:
  // Opens a UDP socket on an ephemeral local port. Throws std::runtime_error when it cannot.
  explicit ScrClient(const ScrClientConfig& config);
  ~ScrClient();
  ScrClient(const ScrClient&) = delete;
  ScrClient& operator=(const ScrClient&) = delete;

  // Sends the init (again every identify_resend_s) until the server answers ***identified***;
  // false when `timeout_s` passes first. Sensor packets that arrive meanwhile are dropped.
  bool identify(double timeout_s);
  // Waits up to `timeout_s` for the server's next message. After kRestart the caller identifies
  // again; after kShutdown the race is over.
  ScrClientEvent receive(double timeout_s, ScrSensors& sensors);
  // Sends a command (clamped to the protocol's ranges).
  void send(const ScrCommand& command);

  const ScrClientCounters& counters() const { return counters_; }
  int localPort() const;

 private:
  // One datagram from the server, or false on time-out (foreign ones are counted and skipped).
  bool receiveFromServer(double timeout_s, std::string& packet);
  void sendText(const std::string& text);

  ScrClientConfig config_;
  int socket_ = -1;
  sockaddr_in server_{};
  ScrClientCounters counters_;
};

}  // namespace bamddpg
