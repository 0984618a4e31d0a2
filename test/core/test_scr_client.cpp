// The SCR client against a misbehaving server of our own on the loopback interface: garbage,
// truncated, oversized and foreign packets are counted and skipped, silence is a time-out, and
// restart and shutdown arrive as events.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <future>
#include <string>

#include "bamddpg/envs/scr_client.h"

using namespace bamddpg;

namespace {

class UdpPeer {
 public:
  UdpPeer() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof(local));
    timeval tv{2, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  }
  ~UdpPeer() { ::close(fd_); }
  int port() const {
    sockaddr_in local{};
    socklen_t size = sizeof(local);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &size);
    return ntohs(local.sin_port);
  }
  // Receives one datagram and remembers its sender as the one to answer.
  std::string receive() {
    char buffer[8192];
    socklen_t size = sizeof(client_);
    const ssize_t n = ::recvfrom(fd_, buffer, sizeof(buffer), 0, reinterpret_cast<sockaddr*>(&client_), &size);
    return n < 0 ? std::string() : std::string(buffer, static_cast<size_t>(n));
  }
  void sendTo(int port, const std::string& text) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(static_cast<uint16_t>(port));
    ::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to));
  }

 private:
  int fd_;
  sockaddr_in client_{};
};

std::string sensorPacket(double speed) {
  ScrSensors s;
  s.speed_x = speed;
  s.track.fill(50.0);
  return formatScrSensors(s);
}

}  // namespace

TEST(ScrClient, SurvivesAMisbehavingServerAndCountsEverything) {
  UdpPeer server, stranger;
  ScrClientConfig config;
  config.server_port = server.port();
  config.identify_resend_s = 0.05;
  ScrClient client(config);

  // Identification: the server ignores the first init, so the client must send it again.
  auto identified = std::async(std::launch::async, [&] { return client.identify(2.0); });
  std::string init = server.receive();
  EXPECT_EQ(init.rfind("SCR(init -90 -75", 0), 0u) << init;
  init = server.receive();
  EXPECT_EQ(init.rfind("SCR(init", 0), 0u) << init;
  server.sendTo(client.localPort(), std::string("***identified***\0", 17));
  ASSERT_TRUE(identified.get());

  ScrSensors sensors;
  server.sendTo(client.localPort(), "this is not a packet");
  server.sendTo(client.localPort(), sensorPacket(10).substr(0, 100));
  server.sendTo(client.localPort(), std::string(5000, '('));
  stranger.sendTo(client.localPort(), sensorPacket(999));  // right format, wrong sender
  server.sendTo(client.localPort(), sensorPacket(42));
  ASSERT_EQ(client.receive(1.0, sensors), ScrClientEvent::kSensors);
  EXPECT_EQ(sensors.speed_x, 42);
  EXPECT_EQ(client.counters().bad_packets, 3u);
  EXPECT_EQ(client.counters().foreign_packets, 1u);

  ScrCommand command;
  command.accel = 0.7;
  command.gear = 2;
  client.send(command);
  std::string reply;
  do {
    reply = server.receive();  // skip inits still queued from identification
  } while (reply.rfind("SCR(init", 0) == 0);
  const ScrCommand parsed = parseScrCommand(reply.data(), reply.size());
  EXPECT_DOUBLE_EQ(parsed.accel, 0.7);
  EXPECT_EQ(parsed.gear, 2);

  // Silence is a time-out, not a hang.
  EXPECT_EQ(client.receive(0.05, sensors), ScrClientEvent::kTimeout);
  EXPECT_EQ(client.counters().timeouts, 1u);
  EXPECT_EQ(sensors.speed_x, 42) << "nothing new arrived: the sensors stay as they were";

  server.sendTo(client.localPort(), "***restart***");
  EXPECT_EQ(client.receive(1.0, sensors), ScrClientEvent::kRestart);
  server.sendTo(client.localPort(), "***identified***");
  EXPECT_TRUE(client.identify(1.0));
  server.sendTo(client.localPort(), "***shutdown***");
  EXPECT_EQ(client.receive(1.0, sensors), ScrClientEvent::kShutdown);
  EXPECT_EQ(client.counters().identifications, 2u);
  EXPECT_EQ(client.counters().restarts, 1u);
  EXPECT_EQ(client.counters().sensor_packets, 1u);
}

TEST(ScrClient, GivesUpIdentifyingWhenNoServerAnswers) {
  UdpPeer silent;
  ScrClientConfig config;
  config.server_port = silent.port();
  config.identify_resend_s = 0.02;
  ScrClient client(config);
  EXPECT_FALSE(client.identify(0.1));
}

TEST(ScrClient, RejectsABadConfiguration) {
  ScrClientConfig config;
  config.server_address = "localhost";  // numeric only
  EXPECT_THROW(ScrClient{config}, std::invalid_argument);
  config = ScrClientConfig{};
  config.server_port = 70000;
  EXPECT_THROW(ScrClient{config}, std::invalid_argument);
  config = ScrClientConfig{};
  config.id = "";
  EXPECT_THROW(ScrClient{config}, std::invalid_argument);
}
