// Against the real simulator: TORCS (Debian's 1.3.7, headless) with our bamddpg_scr robot module,
// started by scripts/torcs_race.sh, driven over UDP by the package's own SCR client.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "../common/child_process.h"
#include "../common/processes.h"
#include "../common/shipped_settings.h"
#include "../common/udp_peer.h"
#include "bamddpg/envs/torcs/scr_client.h"
#include "bamddpg/envs/torcs/scr_link.h"
#include "bamddpg/envs/torcs/torcs_environment.h"
#include "bamddpg/envs/torcs/torcs_race.h"
#include "bamddpg/envs/torcs/torcs_race_rotation.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/checkpoint_policy.h"
#include "bamddpg/run/run_settings.h"
#include "bamddpg/run/torcs_experiment.h"

using namespace bamddpg;

namespace {

// A port of its own per test, away from the SCR default 3001 a user's race may hold.
bamddpg_test::Child startRace(int port, bool sync, const std::string& name, const std::string& track = "road/aalborg") {
  std::vector<std::string> argv = {"bash",         BAMDDPG_TORCS_RACE,
                                   "--driver-dir", BAMDDPG_TORCS_DRIVER_DIR,
                                   "--track",      track,
                                   "--laps",       "1",
                                   "--port",       std::to_string(port),
                                   "--time-limit", "120",
                                   "--timeout-ms", "10",
                                   "--work",       "/tmp/bamddpg_torcs_test_" + name};
  if (sync) argv.push_back("--sync");
  return bamddpg_test::spawn(argv, "/tmp/bamddpg_torcs_test_" + name + ".log");
}

// True when no torcs-bin of this test's races is running (zombies awaiting init count as gone).
bool noTorcsLeft(const std::string& name) {
  const std::string command =
      "ps -eo stat=,args= | grep -v '^Z' | grep -c '[t]orcs-bin -l /tmp/bamddpg_torcs_test_" + name + "'";
  FILE* p = ::popen(command.c_str(), "r");
  int count = -1;
  if (p != nullptr) {
    if (std::fscanf(p, "%d", &count) != 1) count = -1;
    ::pclose(p);
  }
  return count == 0;
}

// A race on port 3116 whose files are in /tmp/bamddpg_torcs_test_NAME (noTorcsLeft(NAME)).
TorcsRaceConfig testRace(const std::string& name) {
  TorcsRaceConfig config;
  config.race_script = BAMDDPG_TORCS_RACE;
  config.driver_dir = BAMDDPG_TORCS_DRIVER_DIR;
  config.port = 3116;
  config.work_dir = "/tmp/bamddpg_torcs_test_" + name;
  return config;
}

// Ends a race started by startRace(name) and checks that its torcs-bin went with it.
void endRace(bamddpg_test::Child& race, const std::string& name) {
  race.terminate();
  EXPECT_NE(race.wait(30.0), -1);
  ::usleep(200000);  // the killed torcs-bin is reaped by init
  EXPECT_TRUE(noTorcsLeft(name));
}

ScrClient makeClient(int port) {
  ScrClientConfig config;
  config.server_port = port;
  config.identify_resend_s = 0.2;
  return ScrClient(config);
}

// The package's fixed driver at about 60 km/h.
ScrCommand steady(const ScrSensors& s) { return followTrackAxis(s, 60.0); }

// Races of our launcher on `port` (and `spare_port`, 0: none) in /tmp/bamddpg_torcs_test_NAME,
// which noTorcsLeft(NAME) looks for; `base` gives the rest of the settings.
TorcsEnvironmentConfig testRaces(int port, int spare_port, const std::string& name,
                                 TorcsEnvironmentConfig base = TorcsEnvironmentConfig{}) {
  base.race.race_script = BAMDDPG_TORCS_RACE;
  base.race.driver_dir = BAMDDPG_TORCS_DRIVER_DIR;
  base.race.port = port;
  base.spare_port = spare_port;
  base.race.work_dir = "/tmp/bamddpg_torcs_test_" + name;
  return base;
}

}  // namespace

TEST(TorcsRobot, IdentifiesDrivesALapAndShutsDown) {
  auto race = startRace(3111, true, "lap");
  ScrClient client = makeClient(3111);
  ASSERT_TRUE(client.identify(60.0)) << race.output();
  TorcsEpisodeJudge judge(TorcsEpisodeConfig{});
  ScrSensors s;
  int steps = 0, on_track = 0;
  double top_speed = 0;
  ScrClientEvent event;
  while ((event = client.receive(20.0, s)) == ScrClientEvent::kSensors) {
    ++steps;
    judge.judge(s);
    top_speed = std::max(top_speed, s.speed_x * kKmhPerMs);
    if (std::abs(s.track_pos) < 1.0) {
      ++on_track;
      for (double edge : s.track) ASSERT_TRUE(edge >= 0.0 && edge <= 200.0) << edge;
    }
    ASSERT_TRUE(std::isfinite(s.angle) && std::abs(s.angle) <= M_PI);
    ASSERT_EQ(s.opponents[0], 200.0) << "no other car in the race";
    client.send(steady(s));
  }
  EXPECT_EQ(event, ScrClientEvent::kShutdown) << "the race must end with ***shutdown***";
  EXPECT_EQ(judge.laps(), 1) << "the simple controller completes Aalborg";
  EXPECT_GT(steps, 5000);  // a lap at about 60 km/h takes over 100 s of 20 ms steps
  EXPECT_GT(on_track, steps * 99 / 100);
  EXPECT_GT(top_speed, 50.0);
  EXPECT_LT(top_speed, 75.0);
  EXPECT_EQ(client.counters().bad_packets, 0u);
  EXPECT_EQ(race.wait(30.0), 0) << "the race must write its results: " << race.output();
  EXPECT_TRUE(noTorcsLeft("lap"));
}

TEST(TorcsRobot, RestartEndsTheRaceAndTheNextRaceIdentifiesAgain) {
  auto race = startRace(3112, true, "restart");
  ScrClient client = makeClient(3112);
  ASSERT_TRUE(client.identify(60.0)) << race.output();
  ScrSensors s;
  for (int step = 0; step < 50; ++step) {
    ASSERT_EQ(client.receive(20.0, s), ScrClientEvent::kSensors);
    client.send(steady(s));
  }
  ASSERT_EQ(client.receive(20.0, s), ScrClientEvent::kSensors);
  ScrCommand restart = steady(s);
  restart.meta = true;
  client.send(restart);
  EXPECT_EQ(client.receive(20.0, s), ScrClientEvent::kRestart);
  race.wait(30.0);  // the process ends; the launcher reports that the race left no results

  auto next = startRace(3112, true, "restart2");
  ASSERT_TRUE(client.identify(60.0)) << next.output();
  ASSERT_EQ(client.receive(20.0, s), ScrClientEvent::kSensors);
  EXPECT_LT(s.dist_raced, 1.0) << "a fresh race starts at the grid";
  EXPECT_EQ(client.counters().identifications, 2u);
  EXPECT_EQ(client.counters().restarts, 1u);
  next.terminate();
  EXPECT_NE(next.wait(30.0), -1) << "the launcher must end, and end torcs-bin, on SIGTERM";
  EXPECT_TRUE(noTorcsLeft("restart"));
}

namespace {
// The next sensor packet from the server (skipping the ***identified*** answers to the inits the
// peer sent while TORCS was still loading); its time.
double nextPacketTime(bamddpg_test::UdpPeer& peer) {
  for (int k = 0; k < 1000; ++k) {
    const std::string packet = peer.receive();
    ScrSensors s;
    if (!packet.empty() && parseScrServerMessage(packet.data(), packet.size(), s) == ScrServerMessage::kSensors) {
      return s.sim_time;
    }
  }
  return std::nan("");  // none came
}
}  // namespace

// A client whose init was answered after its resend interval sends the init again while the race
// already runs: the server must not send that step's packet twice, or the client answers the
// repeat as the next step and every command from then on arrives one step late.
TEST(TorcsRobot, ARepeatedInitFromItsClientDoesNotRepeatTheStep) {
  auto race = startRace(3117, true, "reinit");
  bamddpg_test::UdpPeer peer;
  peer.setTimeout(0.2);
  const ScrClientConfig client;
  const std::string init = formatScrInit(client.id, client.track_angles);
  bool identified = false;
  for (int attempt = 0; attempt < 300 && !identified; ++attempt) {
    peer.sendTo(3117, init);
    identified = peer.receive().rfind("***identified***", 0) == 0;
  }
  ASSERT_TRUE(identified) << race.output();
  peer.setTimeout(5.0);
  double last = nextPacketTime(peer);
  ASSERT_FALSE(std::isnan(last)) << "no sensor packet after the identification";
  peer.sendTo(3117, init);  // the late repeat
  ScrCommand command;
  command.gear = 1;
  for (int step = 0; step < 60; ++step) {
    peer.sendTo(3117, formatScrCommand(command));
    const double now = nextPacketTime(peer);
    ASSERT_GT(now, last) << "step " << step << ": the server sent a step again";
    last = now;
  }
  endRace(race, "reinit");
}

TEST(TorcsRobot, AnotherSocketsInitTakesTheCarOnlyFromASilentClient) {
  auto race = startRace(3119, false, "takeover");
  ScrClient owner = makeClient(3119);
  ASSERT_TRUE(owner.identify(60.0)) << race.output();
  ScrSensors s;
  ScrCommand drive;
  drive.gear = 1;
  drive.accel = 0.3;
  bamddpg_test::UdpPeer intruder;
  intruder.setTimeout(0.05);
  const ScrClientConfig config;
  const std::string init = formatScrInit(config.id, config.track_angles);
  // While the owner answers every step, the intruder's inits get nothing and change nothing.
  for (int step = 0; step < 100; ++step) {
    ASSERT_EQ(owner.receive(5.0, s), ScrClientEvent::kSensors) << "step " << step;
    owner.send(drive);
    if (step % 10 == 0) {
      intruder.sendTo(3119, init);
      EXPECT_EQ(intruder.receive(), "") << "step " << step << ": a second socket took the car";
    }
  }
  // The owner falls silent: after the takeover silence the intruder's init is answered.
  bool taken = false;
  for (int attempt = 0; attempt < 200 && !taken; ++attempt) {
    intruder.sendTo(3119, init);
    taken = intruder.receive().rfind("***identified***", 0) == 0;
  }
  EXPECT_TRUE(taken) << "a client silent for seconds was not replaced";
  endRace(race, "takeover");
}

// A command with hold N drives the next N ticks too: their packets come without answers, one
// tick apart, and then the server waits again (sync mode) for a command of the client's.
TEST(TorcsRobot, AHeldCommandDrivesTheNextTicksWithoutAnswers) {
  auto race = startRace(3121, true, "hold");
  ScrClient client = makeClient(3121);
  ASSERT_TRUE(client.identify(60.0)) << race.output();
  ScrSensors s;
  ASSERT_EQ(client.receive(5.0, s), ScrClientEvent::kSensors);
  double last = s.sim_time;
  const double start = s.dist_raced;
  for (int step = 0; step < 150; ++step) {
    ScrCommand held = steady(s);
    held.hold = 3;
    client.send(held);
    for (int tick = 0; tick < 4; ++tick) {
      ASSERT_EQ(client.receive(5.0, s), ScrClientEvent::kSensors) << "step " << step << " tick " << tick;
      // At the start signal TORCS skipped one call of its robots here (the clock went from -0.02 s
      // to 0.02 s): ticks are checked once the race runs.
      if (last > 0.0) {
        EXPECT_NEAR(s.sim_time - last, 0.02, 0.0025) << "step " << step << " tick " << tick;
      }
      last = s.sim_time;
    }
  }
  EXPECT_GT(s.dist_raced - start, 50.0) << "the held commands drove the car (12 s, 1 s of it before the start)";
  EXPECT_EQ(client.receive(0.5, s), ScrClientEvent::kTimeout) << "after the held ticks the server waits";
  endRace(race, "hold");
}

TEST(TorcsRobot, WithoutAnswersTheRaceGoesOnAfterTheWindow) {
  auto race = startRace(3113, false, "silent");
  ScrClient client = makeClient(3113);
  ASSERT_TRUE(client.identify(60.0)) << race.output();
  ScrSensors s;
  // Never answer: the server waits 10 ms per step, then drives on with the last command.
  for (int step = 0; step < 100; ++step) ASSERT_EQ(client.receive(5.0, s), ScrClientEvent::kSensors) << step;
  EXPECT_GT(s.cur_lap_time, -1.0);
  endRace(race, "silent");
}

// bamddpg_scr_drive --brake: why the learned drivers brake at about half the pedal (docs/racing.md).
// From 200 km/h on michigan's straight, the full pedal locks car1-trb1's front wheels at once
// and the car goes on straight whatever it steers; half the pedal or a slip limit keeps them
// turning and the car steers, at a longer stop.
double reported(const std::string& output, const std::string& key) {
  const size_t at = output.find("\n" + key + ": ");
  return at == std::string::npos ? std::nan("") : std::atof(output.c_str() + at + key.size() + 3);
}

TEST(TorcsRobot, AFullBrakeLocksTheFrontWheelsWhereHalfOfItOrASlipLimitSteers) {
  struct Case {
    std::vector<std::string> flags;
    bool locks;
  };
  std::vector<double> distances;
  for (const Case& c : {Case{{"--brake", "1"}, true}, Case{{"--brake", "0.5"}, false},
                        Case{{"--brake", "1", "--brake-slip-limit", "0.2"}, false}}) {
    auto race = startRace(3134, true, "brake", "oval/michigan");
    std::vector<std::string> argv = {
        BAMDDPG_SCR_DRIVE,    "--port", "3134",          "--upshifts", "83,131,178,227,277",
        "--downshift-margin", "10",     "--brake-steer", "0.3"};
    argv.insert(argv.end(), c.flags.begin(), c.flags.end());
    auto tool = bamddpg_test::spawn(argv, "/tmp/bamddpg_torcs_test_brake_drive.log");
    ASSERT_EQ(tool.wait(120.0), 0) << tool.output();
    const std::string out = "\n" + tool.output();
    const std::string what = ::testing::PrintToString(c.flags) + "\n" + tool.output();
    EXPECT_NE(out.find("\nending: braked\n"), std::string::npos) << what;
    if (c.locks) {
      EXPECT_GE(reported(out, "front_locked_after_s"), 0.0) << what;
      EXPECT_LT(reported(out, "front_locked_after_s"), 0.3) << what;
      EXPECT_LT(reported(out, "track_pos_change"), 0.0) << "locked, it moved left all the same: " << what;
    } else {
      EXPECT_EQ(reported(out, "front_locked_after_s"), -1.0) << what;
      EXPECT_GT(reported(out, "track_pos_change"), 0.1) << "steering left did not move it left: " << what;
    }
    distances.push_back(reported(out, "braking_m"));
    endRace(race, "brake");
  }
  ASSERT_EQ(distances.size(), 3u);
  EXPECT_LT(distances[0], distances[1]) << "locked, the car still stops shortest";
  EXPECT_LT(distances[0], distances[2]);
}

TEST(TorcsEnvironment, EpisodesAreRacesWithEquation14RewardsAndTheSameStart) {
  TorcsEnvironmentConfig config = testRaces(3114, 0, "env");
  float first[kTorcsStateSize], again[kTorcsStateSize], next[kTorcsStateSize];
  {
    TorcsEnvironment env(config);
    env.reset(0, first);
    const float full_throttle[3] = {0.0f, 1.0f, -1.0f};
    double total = 0;
    StepResult r;
    int steps = 0;
    for (; steps < 400 && !r.done(); ++steps) {
      r = env.step(full_throttle, next);
      ASSERT_TRUE(std::isfinite(r.reward));
      total += r.reward;
      EXPECT_NEAR(r.reward, torcsEq14Reward(env.sensors(), TorcsRewardConfig{}), 1e-3);
    }
    EXPECT_GT(env.sensors().speed_x * kKmhPerMs, 30.0) << "km/h after full throttle for " << steps << " steps";
    EXPECT_GT(total, 0.0);
    // A new episode is a new race from the grid: the same first observation.
    env.reset(1, again);
    for (int i = 0; i < kTorcsStateSize; ++i) EXPECT_NEAR(again[i], first[i], 1e-4) << i;
  }
  {
    // Held actions: one step is action_repeat ticks of 0.02 s, its reward their scaled sum.
    config.task.action_repeat = 3;
    config.task.reward_scale = 0.5;
    TorcsEnvironment env(config);
    env.reset(0, first);
    const float full_throttle[3] = {0.0f, 1.0f, -1.0f};
    for (int steps = 0; steps < 100; ++steps) env.step(full_throttle, next);
    ASSERT_TRUE(env.sensors().has_sim_time);
    const double before = env.sensors().sim_time;
    const StepResult r = env.step(full_throttle, next);
    // Three robot calls: 0.02 s apart nominally, 0.022 s when TORCS's 2 ms physics steps round up.
    EXPECT_GE(env.sensors().sim_time - before, 0.06 - 1e-6);
    EXPECT_LE(env.sensors().sim_time - before, 0.066 + 1e-6);
    EXPECT_GT(r.reward, 0.0);
    EXPECT_LT(r.reward, 3 * 0.5 * env.sensors().speed_x * kKmhPerMs * 1.05);  // eq. 14 is in km/h
  }
  ::usleep(200000);
  EXPECT_TRUE(noTorcsLeft("env")) << "the environment ends its race when destroyed";
}

// The gearbox travels with a held command: every tick of a step, the ones our robot module
// drives alone included, shifts at the task's upshift speeds. car1-trb1 holds second gear to
// 131 km/h with the racing gearbox, where the standard one is in third from 80.
TEST(TorcsEnvironment, HeldTicksShiftAtTheTasksUpshiftSpeeds) {
  TorcsEnvironmentConfig config = testRaces(3130, 0, "gears");
  config.task.action_repeat = 4;
  config.task.pedals.brake = BrakeMapping::kPositivePart;
  config.task.gearbox.upshifts = kCar1Trb1RpmUpshifts;
  TorcsEnvironment env(config);
  float state[kTorcsStateSize], next[kTorcsStateSize];
  env.reset(0, state);
  int second_gear_steps = 0;
  for (int steps = 0; steps < 600; ++steps) {
    const ScrCommand target = followTrackAxis(env.sensors(), 115.0);
    const float action[3] = {static_cast<float>(target.steer), static_cast<float>(2.0 * target.accel - 1.0),
                             static_cast<float>(target.brake)};
    const double speed_kmh = env.sensors().speed_x * kKmhPerMs;
    if (env.step(action, next).done()) break;
    // The packet that ends a step shows the gear of the step's held ticks (TORCS takes 0.15 s to
    // shift, so the speeds start well above the 83 km/h upshift).
    if (speed_kmh > 95.0 && speed_kmh < 125.0) {
      EXPECT_EQ(env.sensors().gear, 2) << "at " << speed_kmh << " km/h, step " << steps;
      ++second_gear_steps;
    }
  }
  EXPECT_GT(second_gear_steps, 20) << "the car never held 95-125 km/h";
}

// Full throttle from the grid with car1-trb1's 9000 rpm gearbox: at 0 km/h of margin the car,
// near second gear's limiter at 131 km/h, shifts up, loses speed in the shift and shifts back down
// (in the ticks our robot module holds as in the ones the client answers); a 10 km/h margin keeps
// every upshift.
TEST(TorcsEnvironment, ADownshiftMarginStopsTheGearboxShiftingBackAtFullThrottle) {
  const auto downshifts = [](double margin, int port) {
    TorcsEnvironmentConfig config = testRaces(port, 0, "margin");
    config.task.action_repeat = 4;
    config.task.pedals.brake = BrakeMapping::kPositivePart;
    config.task.gearbox.upshifts = kCar1Trb1RpmUpshifts;
    config.task.gearbox.downshift_margin = margin;
    TorcsEnvironment env(config);
    float state[kTorcsStateSize], next[kTorcsStateSize];
    env.reset(0, state);
    int count = 0;
    int gear = env.sensors().gear;
    // Aalborg's start straight: about 7.5 s from the start signal to the first turn's braking.
    while (env.sensors().cur_lap_time < 7.0) {
      const ScrCommand target = followTrackAxis(env.sensors(), 300.0);
      const float action[3] = {static_cast<float>(target.steer), 1.0f, -1.0f};
      if (env.step(action, next).done()) break;
      if (env.sensors().gear < gear && env.sensors().cur_lap_time > 0.0) ++count;
      gear = env.sensors().gear;
    }
    EXPECT_GE(gear, 3) << "margin " << margin << ": the car did not reach third gear";
    return count;
  };
  EXPECT_GT(downshifts(0.0, 3120), 0) << "the plain gearbox no longer shifts back here: the test shows nothing";
  EXPECT_EQ(downshifts(10.0, 3122), 0);
}

// The client asks for the task's track sensor angles: from the same grid, a sensor reads what
// the default layout's sensor along the same angle reads.
TEST(TorcsEnvironment, TheTrackSensorsLookAlongTheTasksAngles) {
  const auto firstTrack = [](const std::array<double, kScrTrackSensors>& angles, int port) {
    TorcsEnvironmentConfig config = testRaces(port, 0, "angles");
    config.task.track_angles = angles;
    TorcsEnvironment env(config);
    float state[kTorcsStateSize];
    env.reset(0, state);
    return env.sensors().track;
  };
  const auto plain = firstTrack(defaultScrTrackAngles(), 3132);
  // -75 and 75 left out, -2 and 2 added: sensors 1-7 look where the defaults' 2-8 do, 11-17 where 10-16 do.
  const auto forward =
      firstTrack({-90, -60, -45, -30, -20, -15, -10, -5, -2, 0, 2, 5, 10, 15, 20, 30, 45, 60, 90}, 3133);
  for (int i = 1; i <= 7; ++i) EXPECT_NEAR(forward[i], plain[i + 1], 1e-6) << i;
  for (int i = 11; i <= 17; ++i) EXPECT_NEAR(forward[i], plain[i - 1], 1e-6) << i;
  EXPECT_NE(plain[1], plain[2]) << "-75 and -60 read the same: the test would not tell the layouts apart";
}

// A spare race whose wait for a client runs out (an episode before it outlasted the wait) ends
// itself, and the next reset starts it again instead of trying to identify with a parked car until
// the launcher's time limit. The robot's wait is cut to 2 s for the test.
TEST(TorcsEnvironment, ASpareThatGaveUpWaitingIsStartedAgain) {
  TorcsEnvironmentConfig config = testRaces(3124, 3125, "spare");
  config.race.identify_s = 2.0;
  float state[kTorcsStateSize], next[kTorcsStateSize];
  const float coast[3] = {0.0f, 0.0f, -1.0f};
  {
    TorcsEnvironment env(config);
    env.reset(0, state);  // the spare starts loading now and waits 2 s for a client
    env.step(coast, next);
    ::sleep(8);  // ... and gives up meanwhile
    const auto start = std::chrono::steady_clock::now();
    env.reset(1, state);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 30.0) << "the reset waited for the parked spare";
    EXPECT_NO_THROW(env.step(coast, next));
    EXPECT_LT(env.sensors().cur_lap_time, 1.0) << "a fresh race from the grid";
  }
  ::usleep(200000);
  EXPECT_TRUE(noTorcsLeft("spare"));
}

// A race whose port another program holds ends at once: the environment's reset reports it after
// its attempts instead of parking a car until the launcher's time limit.
TEST(TorcsEnvironment, APortInUseIsReportedAtOnce) {
  bamddpg_test::UdpPeer holder(3126);
  ASSERT_TRUE(holder.bound());
  const TorcsEnvironmentConfig config = testRaces(3126, 0, "taken");
  float state[kTorcsStateSize];
  const auto start = std::chrono::steady_clock::now();
  try {
    TorcsEnvironment env(config);
    env.reset(0, state);
    ADD_FAILURE() << "a race on a taken port identified";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("3126"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 90.0);
  ::usleep(200000);
  EXPECT_TRUE(noTorcsLeft("taken"));
}

// The bridge's link on a taken port: after three races that ended at once it says why, names the
// port, and keeps retrying slowly (the holder may go away) until it is stopped.
TEST(ScrLinkWithTorcs, APortInUseIsReportedAfterThreeStarts) {
  bamddpg_test::UdpPeer holder(3129);
  ASSERT_TRUE(holder.bound());
  struct Logs : ScrLinkObserver {
    void onSensors(const ScrSensors&, uint32_t, uint32_t, double) override {}
    void onLog(ScrLinkLogLevel, const std::string& text) override {
      std::lock_guard<std::mutex> lock(mutex);
      lines.push_back(text);
    }
    std::mutex mutex;
    std::vector<std::string> lines;
  } logs;
  ScrLinkConfig config;
  config.client.server_port = 3129;
  config.client.identify_resend_s = 0.05;
  config.launch_races = true;
  config.race = testRaces(3129, 0, "taken_link").race;
  auto link = std::make_unique<ScrLink>(config);
  std::thread thread([&] { link->run(logs); });
  const auto start = std::chrono::steady_clock::now();
  while (link->status().failed_starts < kScrLinkFailedStartsReported &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    ::usleep(50000);
  }
  ::usleep(200000);
  link->stop();
  thread.join();
  EXPECT_GE(link->status().failed_starts, kScrLinkFailedStartsReported);
  EXPECT_EQ(link->status().race, 0u);
  bool named = false;
  for (const std::string& line : logs.lines) {
    named = named || (line.find("port 3129") != std::string::npos && line.find("another program") != std::string::npos);
  }
  EXPECT_TRUE(named) << "no log line names the taken port";
  link.reset();  // its races' zygote goes with it
  EXPECT_TRUE(noTorcsLeft("taken_link"));
}

// torcs-bin SIGKILLed 10 times while the default ensemble trains in-process (active and spare
// races alike, at random moments from a seeded schedule): each kill cuts the episode under way as
// a truncation, the next reset starts a new race, and training goes on. Prints faults injected /
// recovered / lost.
TEST(TorcsFaults, TrainingGoesOnWhileTorcsIsKilledTenTimes) {
  TorcsExperimentConfig c = testing_support::shippedTorcsExperiment();
  c.environment = testRaces(3127, 3128, "kills", c.environment);
  c.environment.step_timeout_s = 2.0;  // a silent simulator is taken for dead after 2 s
  c.ensemble.threads = 1;
  c.train.episodes = 100000;  // ended below, two episodes after the last kill
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, kTorcsStateSize, kTorcsActionSize, c.ensemble.members, replaySeed(1));
  TorcsEnvironment torcs(c.environment);
  std::atomic<int> injected{0};
  std::atomic<bool> stop{false};
  std::thread killer([&] {
    std::mt19937 schedule(1215);
    std::uniform_int_distribution<int> pause_ms(3000, 6000);  // longer than a race start, so resets succeed
    for (int attempt = 0; injected < 10 && attempt < 40 && !stop; ++attempt) {
      std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(schedule)));
      // torcs-bin itself, not the launcher's `timeout` whose command line names it too.
      if (std::system("pkill -KILL -f '^[^ ]*torcs-bin -l /tmp/bamddpg_torcs_test_kills' > /dev/null 2>&1") == 0) {
        std::fprintf(stderr, "kill %d\n", ++injected);
      }
    }
  });
  struct Enough {};
  int episodes = 0, after_last_kill = 0, cut = 0, last_kills = 0;
  const auto began = std::chrono::steady_clock::now();
  try {
    trainBamddpg(ensemble, replay, {&torcs}, c.train, [&](const EpisodeRecord& r) {
      ++episodes;
      if (std::chrono::steady_clock::now() - began > std::chrono::minutes(5)) throw Enough{};  // fails below
      if (torcs.lastEnd() == TorcsEpisodeEnd::kRunning) ++cut;  // ended by neither the task nor its limit
      if (injected != last_kills) {
        last_kills = injected;
        after_last_kill = 0;
      } else if (injected >= 10 && ++after_last_kill >= 2) {
        throw Enough{};
      }
      EXPECT_TRUE(std::isfinite(r.total_reward));
    });
  } catch (const Enough&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << "training stopped: " << e.what();
  }
  stop = true;
  killer.join();
  std::printf(
      "faults injected: %d torcs-bin kills; episodes trained: %d, of them cut under way: %d; training went "
      "on after the last kill: %s\n",
      injected.load(), episodes, cut, after_last_kill >= 2 ? "yes" : "no");
  EXPECT_EQ(injected, 10);
  EXPECT_GE(after_last_kill, 2) << "training did not go on after the last kill";
  EXPECT_GE(cut, 1) << "no kill cut an episode under way";
}

namespace {

// A policy in the repository stores the policy of the settings it trained with (`overlay` over
// the defaults) and, given the defaults, drives the real TORCS with its own: its aggregate
// completes a lap of each of `tracks`. Races in sync mode are deterministic, so this cannot flake.
void expectTheAggregateLaps(const std::string& path, const std::string& overlay,
                            const std::vector<std::string>& tracks) {
  const CheckpointInfo info = inspectCheckpoint(path);
  EXPECT_TRUE(info.actors_only);
  EXPECT_EQ(info.members, 3);
  EXPECT_EQ(info.policy, torcsPolicySettings(testing_support::shippedTorcsExperiment(overlay).environment.task))
      << path << " does not store the policy of config/" << overlay;
  Ensemble policy(ensembleConfigFor(info));
  loadCheckpoint(path, policy);
  TorcsEnvironmentConfig defaults = testing_support::shippedTorcsExperiment().environment;
  defaults.task = drivingPolicy(path, info, defaults.task).task;
  const TorcsEnvironmentConfig training = testRaces(3115, defaults.spare_port, "shipped", defaults);
  for (const std::string& track : tracks) {
    TorcsEnvironment env(lapCheckRace(training, track));
    float state[kTorcsStateSize];
    env.reset(1, state);
    EXPECT_FALSE(noTorcsLeft("shipped")) << "the probe must see the race it drives";
    const PolicyScore lap = evaluatePolicy(policy, env, policy.size(), 1, 1);
    EXPECT_EQ(lap.successes, 1) << track << ": " << lap.average_steps << " steps, "
                                << torcsEpisodeEndName(env.lastEnd());
    EXPECT_GT(lap.total_reward, 100000.0) << track;
  }
  ::usleep(200000);
  EXPECT_TRUE(noTorcsLeft("shipped"));
}

}  // namespace

// policies/aalborg_actors.ckpt: eq. 14, the defaults' policy (docs/experiments/seed_sweeps.md);
// trained on Aalborg, CG1 and CG2 never seen.
TEST(ShippedPolicy, TheEquation14AggregateLapsAalborgCg1AndCg2) {
  expectTheAggregateLaps(BAMDDPG_SHIPPED_POLICY, "torcs_policy.yaml", paperTracks());
}

// policies/racing_actors.ckpt: config/racing.yaml, its gearbox (docs/racing.md); trained on Aalborg.
TEST(ShippedPolicy, TheRacingAggregateLapsAalborgCg1AndCg2) {
  expectTheAggregateLaps(BAMDDPG_RACING_POLICY, "racing.yaml", paperTracks());
}

// policies/road_actors.ckpt: config/racing_road_pulses.yaml, its gearbox with the downshift margin;
// trained on eight other road tracks, it laps the three it never saw.
TEST(ShippedPolicy, TheRoadAggregateLapsAalborgCg1AndCg2) {
  expectTheAggregateLaps(BAMDDPG_ROAD_POLICY, "racing_road_pulses.yaml", paperTracks());
}

// Stopping a race (SIGTERM to the launcher, as TorcsRace does) leaves neither a torcs-bin nor the
// race's temporary directory behind, whichever of its processes is already gone.
TEST(TorcsRace, StopLeavesNoProcessAndNoTemporaryDirectory) {
  const std::string tmp = "/tmp/bamddpg_torcs_test_tmpdir";
  std::filesystem::remove_all(tmp);
  std::filesystem::create_directories(tmp);
  const char* old_tmpdir = std::getenv("TMPDIR");
  const std::string saved = old_tmpdir != nullptr ? old_tmpdir : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  TorcsRaceConfig config;
  config.race_script = BAMDDPG_TORCS_RACE;
  config.driver_dir = BAMDDPG_TORCS_DRIVER_DIR;
  config.port = 3116;
  for (int round = 0; round < 3; ++round) {
    TorcsRace race(config);
    race.start();
    ::usleep(1500000);  // torcs-bin is up, waiting for a client
    EXPECT_TRUE(race.running()) << round;
    race.stop();
    EXPECT_FALSE(race.running());
  }
  if (saved.empty()) {
    ::unsetenv("TMPDIR");
  } else {
    ::setenv("TMPDIR", saved.c_str(), 1);
  }
  ::usleep(200000);
  EXPECT_TRUE(std::filesystem::is_empty(tmp)) << "temporary race directories left in " << tmp;
  EXPECT_TRUE(noTorcsLeft("tmpdir"));  // its races ran in /tmp/bamddpg_torcs_test_tmpdir/...
}

// Only our client drives a race we start: its robot answers the rotation's random SCR id, so a
// local process sending SCR(init) with the protocol's default id (or a guess) is not answered.
TEST(TorcsRace, OnlyTheRotationsOwnClientIdentifies) {
  const TorcsRaceConfig config = testRace("intruder");
  ScrClientConfig ours;
  ours.identify_resend_s = 0.05;
  {
    TorcsRaceRotation races(config, 0, ours);
    races.next();
    ScrClient intruder = makeClient(3116);  // id "SCR", from another socket
    EXPECT_FALSE(intruder.identify(3.0)) << "a client with the default id took the car";
    ScrClientConfig guess = ours;
    guess.server_port = 3116;
    guess.id = "bamddpg-0000000000000000";
    EXPECT_FALSE(ScrClient(guess).identify(0.5)) << "a guessed id took the car";
    EXPECT_TRUE(races.client().identify(30.0)) << "our own client was not answered";
  }
  EXPECT_TRUE(noTorcsLeft("intruder"));
}

// A race's processes hold no descriptor of their owner (its log files; in the bridge, roscpp's
// sockets), even one opened without close-on-exec: the launcher, its guard, the zygote and the
// race it forks keep only their own.
TEST(TorcsRace, ItsProcessesInheritNoDescriptorOfTheirOwner) {
  int leak[2];
  ASSERT_EQ(::pipe(leak), 0);  // without O_CLOEXEC, as a library that forgot it opens one
  struct stat info {};
  ASSERT_EQ(::fstat(leak[0], &info), 0);
  const std::string leaked = "pipe:[" + std::to_string(info.st_ino) + "]";
  const std::string marker = std::to_string(::getpid());
  ::setenv("BAMDDPG_TEST_DESCRIPTORS", marker.c_str(), 1);
  {
    const TorcsRaceConfig config = testRace("descriptors");
    TorcsRace race(config);
    race.start();
    ScrClient client = makeClient(3116);
    ASSERT_TRUE(client.identify(30.0));  // the zygote has forked the race by now
    const auto processes = bamddpg_test::processesWithVariable("BAMDDPG_TEST_DESCRIPTORS=" + marker);
    EXPECT_GE(processes.size(), 3u) << "the launcher, its guard, the zygote and its race";
    for (const auto& p : processes) {
      std::error_code ignored;
      for (const auto& fd : std::filesystem::directory_iterator("/proc/" + std::to_string(p.pid) + "/fd", ignored)) {
        std::error_code error;
        EXPECT_NE(std::filesystem::read_symlink(fd.path(), error).string(), leaked)
            << p.name << " (" << p.pid << ") holds the owner's descriptor as " << fd.path().filename();
      }
    }
  }
  ::unsetenv("BAMDDPG_TEST_DESCRIPTORS");
  ::close(leak[0]);
  ::close(leak[1]);
  EXPECT_TRUE(noTorcsLeft("descriptors"));
}

// The robot's variables inherited from whoever started this process are not obeyed: a
// BAMDDPG_SCR_ZYGOTE_FD names no socket of ours, and times the robot refuses would end every race.
// TorcsRace and a race started by hand set each one themselves, so both races identify.
TEST(TorcsRace, NoInheritedRobotVariableIsObeyed) {
  const std::vector<std::pair<const char*, const char*>> stray{{"BAMDDPG_SCR_ZYGOTE_FD", "7"},
                                                               {"BAMDDPG_SCR_IDENTIFY_S", "0"},
                                                               {"BAMDDPG_SCR_SYNC_LIMIT_S", "never"},
                                                               {"BAMDDPG_SCR_TIMEOUT_MS", "-1"}};
  for (const auto& [name, value] : stray) ::setenv(name, value, 1);
  {
    const TorcsRaceConfig config = testRace("zygote_variable");
    TorcsRace race(config);
    race.start();
    ScrClient client = makeClient(3116);
    EXPECT_TRUE(client.identify(30.0)) << "TorcsRace's race";
  }
  auto by_hand = startRace(3116, true, "zygote_variable_by_hand");
  ScrClient client = makeClient(3116);
  EXPECT_TRUE(client.identify(30.0)) << "torcs_race.sh's race";
  endRace(by_hand, "zygote_variable_by_hand");
  for (const auto& entry : stray) ::unsetenv(entry.first);
  EXPECT_TRUE(noTorcsLeft("zygote_variable"));
}
