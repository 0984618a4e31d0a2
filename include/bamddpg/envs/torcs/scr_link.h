// The TORCS bridge's link, ROS-free: one car over the SCR protocol. It identifies (with a race of
// its own when it launches them: TorcsRaceRotation), hands every sensor packet to its observer,
// sends back the command answering that very packet within the answer window (or, in sync mode,
// waits for it up to the command timeout), restarts races on request or when one ends, and keeps
// a simulated clock that runs on across races. torcs_bridge_node is its ROS adapter: it runs
// run() in its link thread and feeds offerCommand() and requestRestart() from its callbacks.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "bamddpg/envs/torcs/scr_client.h"
#include "bamddpg/envs/torcs/torcs_race_rotation.h"

namespace bamddpg {

// Launched races in a row that end before identifying, after which the link reports the port as
// probably held by another program and retries every 5 s instead of at once.
constexpr int kScrLinkFailedStartsReported = 3;

struct ScrLinkConfig {
  ScrClientConfig client;
  bool sync = true;
  double answer_window_s = 0.01;     // async: a packet's command is sent within this after it
  double command_timeout_s = 20.0;   // sync: the car goes on with the last command after this
  double identify_timeout_s = 60.0;  // a server silent this long is reported (the link keeps trying)
  bool launch_races = false;         // the link starts its races itself (TORCS with our robot)
  TorcsRaceConfig race;              // launch_races: the races (race.port is client.server_port)
  int spare_port = 0;                // launch_races: the next race loads there meanwhile (0: none)
  // The server is our robot module (bamddpg_scr, as in the races the link launches): a held
  // command goes to it with the ticks it holds for (ScrCommand::hold), and it drives them alone,
  // not waiting for an answer per tick; the link then answers none of those packets. False:
  // the link answers every packet itself, as any SCR server needs.
  bool server_holds = false;
  // Throws std::invalid_argument naming the field.
  void validate() const;
};

struct ScrLinkCounters {
  ScrClientCounters link;
  uint64_t commands_sent = 0;
  uint64_t held_commands = 0;     // of those, sent again for a later packet (DriveCommand::hold)
  uint64_t late_commands = 0;     // packets whose command did not come within the window
  uint64_t stale_commands = 0;    // commands for another race than the one driven
  uint64_t invalid_commands = 0;  // NaN or infinite fields: refused
  uint64_t bad_times = 0;         // packets whose simulated time ran backwards or out of range
  uint64_t races_started = 0;
  uint64_t simulator_deaths = 0;  // a launched race that ended while driven
};

struct ScrLinkStatus {
  ScrLinkCounters counters;
  uint32_t race = 0;  // the race being driven (1, 2, ...), 0 before the first
  bool identified = false;
  double silent_s = 0.0;                              // since the last sensor packet or identification
  int failed_starts = 0;                              // launched races in a row that ended before they identified
  double latency_p50_us = 0.0, latency_p99_us = 0.0;  // packet to command, the last 2000 answers
};

// A driver's answer to the packet (race, step); the link adds the gear.
struct DriveCommand {
  uint32_t race = 0;
  uint32_t step = 0;
  double steer = 0.0;     // [-1, 1], left positive
  double throttle = 0.0;  // [0, 1]
  double brake = 0.0;     // [0, 1]
  // The command also answers the next `hold` packets of the race, at once: a driver that repeats
  // its action (TORCS training: 4 ticks per step) waits for one answer's round trip, not four.
  uint32_t hold = 0;
  Gearbox gearbox;  // the gears of this command's ticks
};

enum class CommandVerdict { kTaken, kStale, kInvalid };

struct RestartOutcome {
  bool success = false;
  uint32_t race = 0;
  std::string message;
};

enum class ScrLinkLogLevel { kInfo, kWarn, kError };

// What the link tells its adapter. Called from the thread in run(), except keepRunning().
class ScrLinkObserver {
 public:
  virtual ~ScrLinkObserver() = default;
  // A sensor packet of race `race`, step `step` (0 at each race's first packet), at `stamp_s`
  // seconds of the simulated clock. Its command is awaited once this returns, unless a held
  // command answers it.
  virtual void onSensors(const ScrSensors& sensors, uint32_t race, uint32_t step, double stamp_s) = 0;
  // Right after onSensors of a packet whose command is awaited (none holds for it): the packets
  // since the last such one are the ticks of one command.
  virtual void onCommandAwaited(uint32_t /*race*/, uint32_t /*step*/) {}
  // The race being driven ended (by the server, a restart, a dead simulator or the link's stop).
  virtual void onRaceEnd(uint32_t /*race*/) {}
  // Sync mode, every 100 ms while a command is awaited: the last packet again (a subscriber that
  // connected after it was handed on has missed it).
  virtual void onRepeat() {}
  // A race identified; `track` is its track when the link launches races, else empty.
  virtual void onIdentified(uint32_t /*race*/, const std::string& /*track*/) {}
  // Repeated problems come at most once per few seconds each.
  virtual void onLog(ScrLinkLogLevel /*level*/, const std::string& /*text*/) {}
  // Polled at least every 0.5 s: false ends run() (the adapter's shutdown).
  virtual bool keepRunning() { return true; }
};

// The packet-to-command latency of the last answers (the bridge's own figure of merit: it covers
// handing the state on, the driver's computation and the command's way back).
class LatencyWindow {
 public:
  void add(double seconds);
  // The q-quantile (0..1) in microseconds; 0 when empty.
  double quantileUs(double q) const;

 private:
  static constexpr size_t kSize = 2000;
  std::vector<double> samples_;
  size_t next_ = 0;
};

// The simulated clock across races: each race's time is added to where the last one ended.
// Servers without our simTime extension are taken to call every 0.02 s; TORCS's clock starts
// negative (the grid before the start signal), so each race counts from its first packet.
class ScrRaceClock {
 public:
  // The stamp of packet `step` of the current race (step 0 starts a race). A time that runs
  // backwards or past ros::Time's range (2^32 s) is refused: the clock goes on by one tick and
  // `refused` is set.
  double stamp(const ScrSensors& sensors, uint32_t step, bool& refused);

 private:
  double base_ = 0.0;    // s of simulated time before the current race
  double last_ = 0.0;    // the latest stamp
  double origin_ = 0.0;  // the current race's time at its first packet
};

class ScrLink {
 public:
  // Throws std::invalid_argument for a bad configuration and std::runtime_error when no UDP
  // socket can be opened. Starts nothing.
  explicit ScrLink(const ScrLinkConfig& config);
  ~ScrLink();
  ScrLink(const ScrLink&) = delete;
  ScrLink& operator=(const ScrLink&) = delete;

  // Drives races until stop() or the observer's keepRunning() says no; ends its races.
  void run(ScrLinkObserver& observer);
  // Thread-safe; ends run() within half a second, even under a flood of packets, and wakes every
  // requestRestart() waiting.
  void stop();

  // Thread-safe: a driver's command. Only the one answering the packet being answered is sent.
  CommandVerdict offerCommand(const DriveCommand& command);
  // Thread-safe: a new race (on `track`, when not empty: only with launch_races, and an installed
  // track; the spare after it then loads `next_track`, the next episode's, or `track` when that is
  // empty). Blocks until a race begun after the request has identified, up to `timeout_s`, or
  // until the link stops; refuses at once what it cannot serve, saying why.
  RestartOutcome requestRestart(const std::string& track, double timeout_s, const std::string& next_track = "");
  // Thread-safe.
  ScrLinkStatus status() const;
  const ScrLinkConfig& config() const { return config_; }

 private:
  enum class Answered { kSent, kLate, kInterrupted };
  bool going(ScrLinkObserver& observer) const { return !stopping_ && observer.keepRunning(); }
  // Starts a race when the link launches them; then identifies. False when stopping.
  bool connect(ScrLinkObserver& observer);
  // A race that ended before it identified: reported (throttled once they keep ending) and started again.
  void restartFailedRace(ScrLinkObserver& observer, int failed_starts);
  // One race: packets in, commands out, until the race ends or a restart is asked for.
  void drive(ScrLinkObserver& observer);
  // Sends the command for packet `step`; `server_holds` is set to the packets after it that the
  // server then drives with it alone (ScrLinkConfig::server_holds), which the link must then
  // leave unanswered.
  Answered answer(ScrLinkObserver& observer, const ScrSensors& sensors, uint32_t step,
                  std::chrono::steady_clock::time_point arrived, uint32_t& server_holds);
  // Whether the newest command, one for an earlier packet, holds for packet `step` too (the
  // link answers such packets itself when the server does not hold).
  bool heldByLink(uint32_t step) const;
  void snapshotCounters();
  ScrClient& client() { return races_ ? races_->client() : *client_; }
  ScrClientCounters linkCounters() const { return races_ ? races_->counters() : client_->counters(); }
  bool restartPending() const { return restart_requests_ > restarts_served_; }
  // At most once per `every_s` per call site (`last`).
  void logThrottled(ScrLinkObserver& observer, std::chrono::steady_clock::time_point& last, double every_s,
                    ScrLinkLogLevel level, const std::string& text);

  const ScrLinkConfig config_;
  std::unique_ptr<ScrClient> client_;  // without launch_races
  std::unique_ptr<TorcsRaceRotation> races_;
  std::atomic<bool> stopping_{false};

  // Shared with the callers of the thread-safe methods.
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  DriveCommand newest_;
  bool have_command_ = false;
  // Restart requests are numbered: a race identified while a request was made after its start
  // does not serve that request (the requester wants a race begun after it asked).
  uint64_t restart_requests_ = 0;
  uint64_t restarts_served_ = 0;
  std::string restart_track_;
  std::string restart_next_track_;
  uint32_t race_number_ = 0;
  bool identified_ = false;
  int failed_starts_ = 0;
  ScrLinkCounters counters_;  // the client's copied in by the link thread; the rest counted here
  std::chrono::steady_clock::time_point last_packet_;
  LatencyWindow latency_;

  // The link thread's own.
  ScrRaceClock clock_;
  ScrCommand last_command_;
  std::chrono::steady_clock::time_point last_late_log_, last_identify_log_;
};

}  // namespace bamddpg
