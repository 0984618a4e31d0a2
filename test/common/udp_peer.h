// A UDP socket on the loopback interface for the tests: a fake SCR server (or a stranger) that
// receives datagrams, remembers who sent the last one, and sends whatever it is told to.
#pragma once

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace bamddpg_test {

class UdpPeer {
 public:
  // Port 0: an ephemeral one.
  explicit UdpPeer(int port = 0) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    local.sin_port = htons(static_cast<uint16_t>(port));
    bound_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local)) == 0;
    setTimeout(2.0);
  }
  ~UdpPeer() { ::close(fd_); }
  UdpPeer(const UdpPeer&) = delete;
  UdpPeer& operator=(const UdpPeer&) = delete;

  bool bound() const { return bound_; }
  int port() const {
    sockaddr_in local{};
    socklen_t size = sizeof(local);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &size);
    return ntohs(local.sin_port);
  }
  void setTimeout(double seconds) {
    timeval tv{static_cast<time_t>(seconds), static_cast<suseconds_t>((seconds - static_cast<time_t>(seconds)) * 1e6)};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  // One datagram (empty on time-out); its sender becomes the one answer() replies to.
  std::string receive() {
    char buffer[8192];
    socklen_t size = sizeof(sender_);
    const ssize_t n = ::recvfrom(fd_, buffer, sizeof(buffer), 0, reinterpret_cast<sockaddr*>(&sender_), &size);
    return n < 0 ? std::string() : std::string(buffer, static_cast<size_t>(n));
  }
  int senderPort() const { return ntohs(sender_.sin_port); }
  void answer(const std::string& text) { sendTo(senderPort(), text); }
  void sendTo(int port, const std::string& text) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(static_cast<uint16_t>(port));
    ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to));
  }

 private:
  int fd_;
  bool bound_ = false;
  sockaddr_in sender_{};
};

}  // namespace bamddpg_test
