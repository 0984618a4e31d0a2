#include "bamddpg/envs/torcs/scr_client.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace bamddpg {

namespace {
using Clock = std::chrono::steady_clock;

double secondsUntil(Clock::time_point deadline) {
  return std::chrono::duration<double>(deadline - Clock::now()).count();
}
}  // namespace

void ScrClientConfig::validate() const {
  in_addr address{};
  if (::inet_pton(AF_INET, server_address.c_str(), &address) != 1) {
    throw std::invalid_argument("scr client: server_address '" + server_address + "' is not a numeric IPv4 address");
  }
  if (server_port < 1 || server_port > 65535) {
    throw std::invalid_argument("scr client: server_port " + std::to_string(server_port) + " is not a UDP port");
  }
  if (id.empty() || id.find('(') != std::string::npos) {
    throw std::invalid_argument("scr client: id must be a non-empty word without '('");
  }
  if (!(identify_resend_s > 0.0)) throw std::invalid_argument("scr client: identify_resend_s must be > 0");
}

ScrClient::ScrClient(const ScrClientConfig& config) : config_(config) {
  config_.validate();
  server_.sin_family = AF_INET;
  server_.sin_port = htons(static_cast<uint16_t>(config_.server_port));
  ::inet_pton(AF_INET, config_.server_address.c_str(), &server_.sin_addr);
  socket_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (socket_ < 0)
    throw std::runtime_error(std::string("scr client: cannot open a UDP socket: ") + std::strerror(errno));
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_ANY);
  if (::bind(socket_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(socket_);
    throw std::runtime_error("scr client: cannot bind a UDP socket: " + why);
  }
}

ScrClient::~ScrClient() {
  if (socket_ >= 0) ::close(socket_);
}

int ScrClient::localPort() const {
  sockaddr_in local{};
  socklen_t size = sizeof(local);
  ::getsockname(socket_, reinterpret_cast<sockaddr*>(&local), &size);
  return ntohs(local.sin_port);
}

void ScrClient::sendText(const std::string& text) {
  // UDP: a lost or refused datagram is the protocol's normal failure (the server times out and
  // reuses the last command), so a failed send is not an error here.
  ::sendto(socket_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&server_), sizeof(server_));
}

bool ScrClient::receiveFromServer(double timeout_s, std::string& packet) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  char buffer[kScrMaxPacketBytes + 1];
  for (bool first = true;; first = false) {
    const double left = secondsUntil(deadline);
    // Past the deadline only the first look is taken: a flood of foreign packets must not keep
    // the caller here (it would never look at its shutdown flag again).
    if (left <= 0.0 && !first) return false;
    pollfd fd{socket_, POLLIN, 0};
    const int ready = ::poll(&fd, 1, left <= 0.0 ? 0 : static_cast<int>(left * 1000.0 + 0.999));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) return false;
    sockaddr_in from{};
    socklen_t from_size = sizeof(from);
    const ssize_t n =
        ::recvfrom(socket_, buffer, sizeof(buffer), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_size);
    if (n < 0) continue;  // e.g. ICMP port unreachable from an earlier send: nothing to read
    if (from.sin_addr.s_addr != server_.sin_addr.s_addr || from.sin_port != server_.sin_port) {
      ++counters_.foreign_packets;
      continue;
    }
    packet.assign(buffer, static_cast<size_t>(n));  // n > kScrMaxPacketBytes means oversized: the parser refuses it
    return true;
  }
}

bool ScrClient::identify(double timeout_s) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  const std::string init = formatScrInit(config_.id, config_.track_angles);
  std::string packet;
  ScrSensors ignored;
  while (secondsUntil(deadline) > 0.0) {
    sendText(init);
    const auto resend = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(config_.identify_resend_s));
    const auto until = std::min(resend, deadline);
    while (secondsUntil(until) > 0.0 && receiveFromServer(secondsUntil(until), packet)) {
      try {
        if (parseScrServerMessage(packet.data(), packet.size(), ignored) == ScrServerMessage::kIdentified) {
          ++counters_.identifications;
          return true;
        }
      } catch (const ScrParseError&) {
        ++counters_.bad_packets;
      }
    }
  }
  return false;
}

ScrClientEvent ScrClient::receive(double timeout_s, ScrSensors& sensors) {
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  std::string packet;
  // At least one look; after the deadline none more, however many bad packets the server sends.
  for (bool first = true; (first || secondsUntil(deadline) > 0.0) && receiveFromServer(secondsUntil(deadline), packet);
       first = false) {
    try {
      switch (parseScrServerMessage(packet.data(), packet.size(), sensors)) {
        case ScrServerMessage::kSensors:
          ++counters_.sensor_packets;
          return ScrClientEvent::kSensors;
        case ScrServerMessage::kRestart:
          ++counters_.restarts;
          return ScrClientEvent::kRestart;
        case ScrServerMessage::kShutdown:
          ++counters_.shutdowns;
          return ScrClientEvent::kShutdown;
        case ScrServerMessage::kIdentified:
          break;  // a late answer to a repeated init
      }
    } catch (const ScrParseError&) {
      ++counters_.bad_packets;
    }
  }
  ++counters_.timeouts;
  return ScrClientEvent::kTimeout;
}

void ScrClient::send(const ScrCommand& command) { sendText(formatScrCommand(command)); }

}  // namespace bamddpg
