#include "scr_server.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace bamddpg {
namespace torcs_robot {

namespace {
using Clock = std::chrono::steady_clock;

std::string environment(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

// A number from the environment, in [low, high] (or (0, high] when low is 0 and `positive`),
// read in the C locale's form; anything else is an error naming the variable (atoi would bind
// port 0 for "abc" and wrap ports above 65535; a zero wait would break every race).
template <typename T>
T numberFromEnvironment(const char* name, const char* fallback, T low, T high, bool positive = false) {
  const std::string text = environment(name, fallback);
  T value{};
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  const bool in_range = value >= low && value <= high && (!positive || value > T{0});
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !in_range) {
    throw std::runtime_error("bamddpg_scr: " + std::string(name) + "='" + text + "' is not a number in " +
                             (positive ? "(" : "[") + std::to_string(low) + ", " + std::to_string(high) + "]");
  }
  return value;
}

double seconds(Clock::time_point from) { return std::chrono::duration<double>(Clock::now() - from).count(); }
}  // namespace

ScrServerConfig ScrServerConfig::fromEnvironment(int car_index) {
  ScrServerConfig c;
  c.address = environment("BAMDDPG_SCR_ADDRESS", "127.0.0.1");
  c.port = numberFromEnvironment<int>("BAMDDPG_SCR_PORT", "3001", 1, 65535 - car_index) + car_index;
  c.id = environment("BAMDDPG_SCR_ID", "SCR");
  // Bounded so that poll()'s int milliseconds cannot overflow.
  c.timeout_s = numberFromEnvironment<double>("BAMDDPG_SCR_TIMEOUT_MS", "10", 0.0, 600000.0, true) / 1000.0;
  const std::string sync = environment("BAMDDPG_SCR_SYNC", "0");
  if (sync != "0" && sync != "1")
    throw std::runtime_error("bamddpg_scr: BAMDDPG_SCR_SYNC='" + sync + "' is not 0 or 1");
  c.sync = sync == "1";
  c.sync_limit_s = numberFromEnvironment<double>("BAMDDPG_SCR_SYNC_LIMIT_S", "30", 0.0, 86400.0, true);
  c.identify_s = numberFromEnvironment<double>("BAMDDPG_SCR_IDENTIFY_S", "60", 0.0, 86400.0, true);
  return c;
}

ScrServer::ScrServer(const ScrServerConfig& config) : config_(config) {
  socket_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(static_cast<uint16_t>(config_.port));
  if (socket_ < 0 || ::inet_pton(AF_INET, config_.address.c_str(), &local.sin_addr) != 1 ||
      ::bind(socket_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string why = std::strerror(errno);
    if (socket_ >= 0) ::close(socket_);
    throw std::runtime_error("bamddpg_scr: cannot listen on " + config_.address + ":" + std::to_string(config_.port) +
                             ": " + why);
  }
}

ScrServer::~ScrServer() {
  if (socket_ >= 0) ::close(socket_);
}

void ScrServer::sendText(const std::string& text) {
  if (!identified_) return;
  ::sendto(socket_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&client_), sizeof(client_));
}

ScrServer::Received ScrServer::receive(double timeout_s, ScrCommand& command) {
  pollfd fd{socket_, POLLIN, 0};
  if (::poll(&fd, 1, static_cast<int>(timeout_s * 1000.0 + 0.999)) <= 0) return Received::kNothing;
  char buffer[kScrMaxPacketBytes + 1];
  sockaddr_in from{};
  socklen_t from_size = sizeof(from);
  const ssize_t n = ::recvfrom(socket_, buffer, sizeof(buffer), 0, reinterpret_cast<sockaddr*>(&from), &from_size);
  if (n <= 0) return Received::kOther;
  std::array<double, kScrTrackSensors> angles;
  if (parseScrInit(buffer, static_cast<size_t>(n), config_.id, angles)) {
    static const char kIdentified[] = "***identified***";
    // The client we answer, sending its init again because our first answer came after its resend
    // interval: confirm, but it is not a new client, and the step's packet must not go out twice
    // (it would take the repeat for the next step and answer every step one step late).
    if (identified_ && from.sin_addr.s_addr == client_.sin_addr.s_addr && from.sin_port == client_.sin_port) {
      last_heard_ = Clock::now();
      ::sendto(socket_, kIdentified, sizeof(kIdentified), 0, reinterpret_cast<const sockaddr*>(&client_),
               sizeof(client_));
      return Received::kOther;
    }
    // Another socket: it takes the car only from no client, or from one that has gone silent (it
    // died, or restarted with a new socket); a second process sending an init mid-race is ignored
    // and counted, instead of taking the car and ending the race with meta 1.
    if (identified_ && !client_silent_ && seconds(last_heard_) < kTakeoverSilenceS) {
      ++foreign_inits_;
      return Received::kOther;
    }
    client_ = from;
    client_silent_ = false;
    last_heard_ = Clock::now();
    identified_ = true;
    angles_ = angles;
    ::sendto(socket_, kIdentified, sizeof(kIdentified), 0, reinterpret_cast<const sockaddr*>(&client_),
             sizeof(client_));
    return Received::kInit;
  }
  if (!identified_ || from.sin_addr.s_addr != client_.sin_addr.s_addr || from.sin_port != client_.sin_port) {
    return Received::kOther;  // not our client
  }
  last_heard_ = Clock::now();
  try {
    command = parseScrCommand(buffer, static_cast<size_t>(n));
    return Received::kCommand;
  } catch (const ScrParseError&) {
    ++bad_packets_;
    return Received::kOther;
  }
}

bool ScrServer::waitForClient() {
  const auto start = Clock::now();
  ScrCommand ignored;
  while (seconds(start) < config_.identify_s) {
    if (receive(0.5, ignored) == Received::kInit) return true;
  }
  return false;
}

std::string ScrServer::send(const ScrSensors& sensors) {
  std::string packet = formatScrSensors(sensors);
  sendText(packet);
  return packet;
}

bool ScrServer::exchange(const ScrSensors& sensors, ScrCommand& command) {
  const std::string packet = send(sensors);
  const auto start = Clock::now();
  // In sync mode a client that let the limit pass once is taken as gone: the race goes on with the
  // normal window (and its last command) instead of waiting the limit again every step.
  const double window = config_.sync && !client_silent_ ? config_.sync_limit_s : config_.timeout_s;
  for (double left = window; left > 0.0; left = window - seconds(start)) {
    switch (receive(left, command)) {
      case Received::kCommand:
        client_silent_ = false;
        return true;
      case Received::kInit:
        sendText(packet);
        break;  // re-identified: it still needs this step
      case Received::kNothing:
        left = 0.0;
        break;
      case Received::kOther:
        break;
    }
    if (left <= 0.0) break;
  }
  ++timeouts_;
  if (config_.sync) client_silent_ = true;
  return false;
}

void ScrServer::sendRestart() { sendText("***restart***"); }
void ScrServer::sendShutdown() { sendText("***shutdown***"); }

}  // namespace torcs_robot
}  // namespace bamddpg
