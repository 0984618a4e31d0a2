// The SCR client against a misbehaving server of our own on the loopback interface: garbage,
// truncated, oversized and foreign packets are counted and skipped, silence is a time-out, and
// restart and shutdown arrive as events.
#include <gtest/gtest.h>

#include <future>
#include <string>

#include "../common/udp_peer.h"
#include "bamddpg/envs/torcs/scr_client.h"

using namespace bamddpg;
using bamddpg_test::UdpPeer;

namespace {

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
  EXPECT_DOUBLE_EQ(sensors.speed_x, 42);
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
  EXPECT_DOUBLE_EQ(sensors.speed_x, 42) << "nothing new arrived: the sensors stay as they were";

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
