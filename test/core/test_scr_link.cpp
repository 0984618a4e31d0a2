// ScrLink, the bridge's link without ROS, against a fake SCR server of the test's own on
// loopback: the answer window and sync waits, which commands are taken, restarts, the clock
// across races, and stopping promptly under a flood of packets.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "../common/udp_peer.h"
#include "bamddpg/envs/torcs/scr_link.h"
#include "bamddpg/envs/torcs/torcs_task.h"

using namespace bamddpg;
using bamddpg_test::UdpPeer;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int kPort = 3161;

struct Seen {
  uint32_t race, step;
  double stamp_s, speed_x;
};

// Records what the link hands on; answers each packet itself when `driver` is set.
class Recorder : public ScrLinkObserver {
 public:
  std::function<void(const Seen&)> driver;
  void onSensors(const ScrSensors& sensors, uint32_t race, uint32_t step, double stamp_s) override {
    const Seen seen{race, step, stamp_s, sensors.speed_x};
    {
      std::lock_guard<std::mutex> lock(mutex);
      states.push_back(seen);
    }
    if (driver) driver(seen);
  }
  void onRepeat() override { ++repeats; }
  void onIdentified(uint32_t race, const std::string&) override { identified.push_back(race); }
  std::vector<Seen> snapshot() {
    std::lock_guard<std::mutex> lock(mutex);
    return states;
  }
  std::mutex mutex;
  std::vector<Seen> states;
  std::vector<uint32_t> identified;
  std::atomic<int> repeats{0};
};

ScrLinkConfig linkConfig(bool sync, bool server_holds = false) {
  ScrLinkConfig config;
  config.server_holds = server_holds;
  config.client.server_port = kPort;
  config.client.identify_resend_s = 0.05;
  config.sync = sync;
  config.command_timeout_s = 0.5;
  config.answer_window_s = 0.05;
  return config;
}

// `sim_time` NaN: a packet without our simTime extension.
std::string packet(double speed_ms, double sim_time = std::nan("")) {
  ScrSensors s;
  s.speed_x = speed_ms;
  s.track.fill(50.0);
  if (!std::isnan(sim_time)) {
    s.has_sim_time = true;
    s.sim_time = sim_time;
  }
  return formatScrSensors(s);
}

// The server's side of an identification: the next init, answered.
void identify(UdpPeer& server) {
  for (int i = 0; i < 100; ++i) {
    if (server.receive().rfind("SCR(init", 0) == 0) {
      server.answer("***identified***");
      return;
    }
  }
  ADD_FAILURE() << "no init came";
}

// The next datagram from the link that is not an init.
ScrCommand nextCommand(UdpPeer& server) {
  for (int i = 0; i < 100; ++i) {
    const std::string text = server.receive();
    if (text.empty()) break;
    if (text.rfind("SCR(init", 0) != 0) return parseScrCommand(text.data(), text.size());
  }
  ADD_FAILURE() << "no command came";
  return ScrCommand{};
}

bool waitFor(const std::function<bool()>& done, double seconds = 5.0) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

DriveCommand command(uint32_t race, uint32_t step, double steer, double throttle = 0.5) {
  DriveCommand c;
  c.race = race;
  c.step = step;
  c.steer = steer;
  c.throttle = throttle;
  return c;
}

// A link running against the test's fake server: the set-up every link test shares. `driver`,
// when set, answers each packet the link hands on.
class RunningLink {
 public:
  explicit RunningLink(bool sync, std::function<void(ScrLink&, const Seen&)> driver = nullptr,
                       bool server_holds = false)
      : link(linkConfig(sync, server_holds)) {
    if (driver) recorder.driver = [this, driver](const Seen& seen) { driver(link, seen); };
    thread_ = std::thread([this] { link.run(recorder); });
  }
  ~RunningLink() { stop(); }
  // The server's side of the identification, then until the link knows it.
  void identified() {
    identify(server);
    ASSERT_TRUE(waitFor([&] { return link.status().identified; }));
  }
  // Identified, and race 1's first packet (5 m/s) handed on.
  void firstPacketHandedOn() {
    ASSERT_TRUE(server.bound());
    identified();
    server.answer(packet(5.0));
    ASSERT_TRUE(waitFor([&] { return recorder.snapshot().size() == 1; }));
  }
  void stop() {
    if (!thread_.joinable()) return;
    link.stop();
    thread_.join();
  }

  UdpPeer server{kPort};
  ScrLink link;
  Recorder recorder;

 private:
  std::thread thread_;
};

}  // namespace

TEST(ScrLink, AnswersEachPacketWithItsOwnCommandAndCountsTheRest) {
  RunningLink running(true);
  UdpPeer& server = running.server;
  ScrLink& link = running.link;
  Recorder& recorder = running.recorder;
  ASSERT_TRUE(server.bound());
  running.identified();
  EXPECT_EQ(link.status().race, 1u);

  server.answer(packet(20.0));
  ASSERT_TRUE(waitFor([&] { return recorder.snapshot().size() == 1; }));
  // An old step's command, another race's and a NaN one are not sent; this step's is.
  EXPECT_EQ(link.offerCommand(command(2, 0, 0.9)), CommandVerdict::kStale);
  DriveCommand nan = command(1, 0, std::nan(""));
  EXPECT_EQ(link.offerCommand(nan), CommandVerdict::kInvalid);
  EXPECT_EQ(link.offerCommand(command(1, 7, 0.9)), CommandVerdict::kTaken);  // not this packet's step
  EXPECT_EQ(link.offerCommand(command(1, 0, 0.25)), CommandVerdict::kTaken);
  ScrCommand sent = nextCommand(server);
  EXPECT_DOUBLE_EQ(sent.steer, 0.25);
  EXPECT_DOUBLE_EQ(sent.accel, 0.5);
  EXPECT_EQ(sent.gear, automaticGear(20.0));

  // No command: sync mode repeats the state while waiting, then sends the last command again.
  const auto asked = Clock::now();
  server.answer(packet(20.0));
  sent = nextCommand(server);
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - asked).count(), 0.45);
  EXPECT_DOUBLE_EQ(sent.steer, 0.25);
  EXPECT_GE(recorder.repeats.load(), 3);

  running.stop();
  const ScrLinkCounters c = link.status().counters;
  EXPECT_EQ(c.commands_sent, 1u);
  EXPECT_EQ(c.late_commands, 1u);
  EXPECT_EQ(c.stale_commands, 1u);
  EXPECT_EQ(c.invalid_commands, 1u);
  EXPECT_EQ(c.link.sensor_packets, 2u);
}

TEST(ScrLink, AHeldCommandAnswersTheNextPacketsAtOnce) {
  RunningLink running(true);
  UdpPeer& server = running.server;
  ScrLink& link = running.link;
  ASSERT_NO_FATAL_FAILURE(running.firstPacketHandedOn());
  DriveCommand held = command(1, 0, 0.3);
  held.hold = 2;
  EXPECT_EQ(link.offerCommand(held), CommandVerdict::kTaken);
  EXPECT_DOUBLE_EQ(nextCommand(server).steer, 0.3);
  // Steps 1 and 2 are answered with it at once, each with the gear of its own speed; step 3 waits
  // for a command of its own (sync mode: the last one again after the command timeout).
  const double speeds[] = {30.0, 40.0};
  for (double speed : speeds) {
    const auto asked = Clock::now();
    server.answer(packet(speed));
    const ScrCommand sent = nextCommand(server);
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - asked).count(), 0.3) << "a held answer waited";
    EXPECT_DOUBLE_EQ(sent.steer, 0.3);
    EXPECT_EQ(sent.gear, automaticGear(speed));
  }
  const auto asked = Clock::now();
  server.answer(packet(40.0));
  nextCommand(server);
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - asked).count(), 0.45) << "step 3 was not held";
  running.stop();
  const ScrLinkCounters c = link.status().counters;
  EXPECT_EQ(c.commands_sent, 3u);
  EXPECT_EQ(c.held_commands, 2u);
  EXPECT_EQ(c.late_commands, 1u);
}

TEST(ScrLink, AServerThatHoldsIsToldTheHoldAndItsHeldPacketsAreLeftUnanswered) {
  RunningLink running(true, nullptr, true);
  UdpPeer& server = running.server;
  ScrLink& link = running.link;
  ASSERT_NO_FATAL_FAILURE(running.firstPacketHandedOn());
  DriveCommand held = command(1, 0, 0.3);
  held.hold = 2;
  held.gearbox.upshifts = kCar1Trb1RpmUpshifts;
  EXPECT_EQ(link.offerCommand(held), CommandVerdict::kTaken);
  const ScrCommand sent = nextCommand(server);
  EXPECT_DOUBLE_EQ(sent.steer, 0.3);
  EXPECT_EQ(sent.hold, 2) << "the server drives the held ticks itself";
  EXPECT_EQ(sent.gearbox.upshifts, kCar1Trb1RpmUpshifts) << "with the command's gearbox";
  // Steps 1 and 2 go out unanswered by the server: handed on, and nothing sent for them.
  server.answer(packet(30.0));
  server.answer(packet(40.0));
  ASSERT_TRUE(waitFor([&] { return running.recorder.snapshot().size() == 3; }));
  server.setTimeout(0.3);
  EXPECT_EQ(server.receive(), "") << "a packet the server held was answered";
  // Step 3 is the server's to wait for again: answered by its own command, which holds nothing.
  server.answer(packet(40.0));
  ASSERT_TRUE(waitFor([&] { return running.recorder.snapshot().size() == 4; }));
  EXPECT_EQ(link.offerCommand(command(1, 3, -0.2)), CommandVerdict::kTaken);
  server.setTimeout(2.0);
  const ScrCommand next = nextCommand(server);
  EXPECT_DOUBLE_EQ(next.steer, -0.2);
  EXPECT_EQ(next.hold, 0);
  running.stop();
  const std::vector<Seen> seen = running.recorder.snapshot();
  for (uint32_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k].step, k);
  const ScrLinkCounters c = link.status().counters;
  EXPECT_EQ(c.commands_sent, 2u);
  EXPECT_EQ(c.held_commands, 2u);
  EXPECT_EQ(c.late_commands, 0u);
}

TEST(ScrLink, OutsideTheAnswerWindowTheServerDrivesOn) {
  RunningLink running(false, [](ScrLink& link, const Seen& s) {
    if (s.step == 0) link.offerCommand(command(s.race, s.step, -0.5));  // in time
  });
  UdpPeer& server = running.server;
  ScrLink& link = running.link;
  identify(server);
  server.answer(packet(10.0));
  EXPECT_DOUBLE_EQ(nextCommand(server).steer, -0.5);
  server.answer(packet(10.0));  // no driver for step 1: nothing is sent within the window
  ASSERT_TRUE(waitFor([&] { return link.status().counters.late_commands == 1; }));
  EXPECT_EQ(running.recorder.repeats.load(), 0) << "only sync mode repeats states";
  running.stop();
  EXPECT_EQ(link.status().counters.commands_sent, 1u);
}

TEST(ScrLink, ARestartAsksTheServerAndIsServedByTheNextRace) {
  RunningLink running(true, [](ScrLink& link, const Seen& s) { link.offerCommand(command(s.race, s.step, 0.0)); });
  UdpPeer& server = running.server;
  ScrLink& link = running.link;
  Recorder& recorder = running.recorder;
  identify(server);
  server.answer(packet(5.0, 1.00));
  nextCommand(server);
  server.answer(packet(5.0, 1.02));
  nextCommand(server);

  // A track change needs races of the link's own; it is refused at once.
  const RestartOutcome refused = link.requestRestart("road/g-track-1", 1.0);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("does not launch races"), std::string::npos) << refused.message;

  auto restarted = std::async(std::launch::async, [&] { return link.requestRestart("", 10.0); });
  EXPECT_TRUE(nextCommand(server).meta) << "the server is asked to restart (meta 1)";
  identify(server);
  const RestartOutcome outcome = restarted.get();
  EXPECT_TRUE(outcome.success) << outcome.message;
  EXPECT_EQ(outcome.race, 2u);
  // The clock runs on across races: race 2 starts one tick after race 1's last packet, however
  // its own time begins (TORCS's is negative on the grid).
  server.answer(packet(0.0, -0.5));
  nextCommand(server);
  server.answer(packet(0.0, -0.48));
  nextCommand(server);
  // A time running backwards is refused and counted; the clock goes on by a tick.
  server.answer(packet(0.0, -3.0));
  nextCommand(server);
  running.stop();
  const std::vector<Seen> seen = recorder.snapshot();
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(seen[2].race, 2u);
  EXPECT_EQ(seen[2].step, 0u);
  EXPECT_NEAR(seen[1].stamp_s - seen[0].stamp_s, 0.02, 1e-9);
  EXPECT_NEAR(seen[2].stamp_s - seen[1].stamp_s, 0.02, 1e-9);
  EXPECT_NEAR(seen[3].stamp_s - seen[2].stamp_s, 0.02, 1e-9);
  EXPECT_NEAR(seen[4].stamp_s - seen[3].stamp_s, 0.02, 1e-9);
  EXPECT_EQ(link.status().counters.bad_times, 1u);
  EXPECT_EQ(recorder.identified, (std::vector<uint32_t>{1, 2}));
}

TEST(ScrLink, StopEndsRunAndWaitingRestartsPromptlyUnderAFlood) {
  RunningLink running(true);
  UdpPeer& server = running.server;
  ScrLink& link = running.link;
  UdpPeer stranger;
  running.identified();
  const int link_port = server.senderPort();
  // Nobody identifies the restart's race: the request waits until the link stops.
  auto restart = std::async(std::launch::async, [&] { return link.requestRestart("", 60.0); });
  std::atomic<bool> flooding{true};
  std::atomic<long> sent{0};
  std::thread flood([&] {
    const std::string garbage = packet(1.0);
    while (flooding) {
      stranger.sendTo(link_port, garbage);          // foreign
      server.sendTo(link_port, "(((not a packet");  // the server's own address, unparsable
      sent += 2;
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto stopped = Clock::now();
  running.stop();
  const double run_ended_s = std::chrono::duration<double>(Clock::now() - stopped).count();
  const RestartOutcome outcome = restart.get();
  const double restart_ended_s = std::chrono::duration<double>(Clock::now() - stopped).count();
  flooding = false;
  flood.join();
  const ScrLinkCounters c = link.status().counters;
  std::printf(
      "flood: %ld datagrams sent, %lu foreign and %lu bad counted; run() ended %.3f s after stop(), the "
      "waiting restart %.3f s\n",
      sent.load(), static_cast<unsigned long>(c.link.foreign_packets), static_cast<unsigned long>(c.link.bad_packets),
      run_ended_s, restart_ended_s);
  EXPECT_GT(c.link.foreign_packets + c.link.bad_packets, 1000u) << "the flood did not reach the link";
  // Half a second of polling, with room for a loaded machine.
  EXPECT_LT(run_ended_s, 1.5);
  EXPECT_LT(restart_ended_s, 1.5);
  EXPECT_FALSE(outcome.success);
  EXPECT_EQ(outcome.message, "the bridge is shutting down");
}

TEST(ScrLink, TheClockRefusesTimesPastRosTimesRange) {
  ScrRaceClock clock;
  ScrSensors s;
  s.has_sim_time = true;
  s.sim_time = 10.0;
  bool refused = true;
  EXPECT_DOUBLE_EQ(clock.stamp(s, 0, refused), 0.02);
  EXPECT_FALSE(refused);
  s.sim_time = 1e12;  // a server's clock gone wild: ros::Time would throw
  const double stamp = clock.stamp(s, 1, refused);
  EXPECT_TRUE(refused);
  EXPECT_DOUBLE_EQ(stamp, 0.04);
  s.sim_time = 10.04;
  EXPECT_NEAR(clock.stamp(s, 2, refused), 0.06, 1e-9);
  EXPECT_FALSE(refused);
}

TEST(ScrLinkConfig, RefusesWhatCannotWork) {
  ScrLinkConfig config = linkConfig(true);
  config.answer_window_s = 0.0;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config = linkConfig(true);
  config.client.server_address = "localhost";  // not numeric
  EXPECT_THROW(ScrLink{config}, std::invalid_argument);
  config = linkConfig(true);
  config.launch_races = true;
  config.race.race_script = "/nonexistent/torcs_race.sh";
  EXPECT_THROW(config.validate(), std::invalid_argument);
}
