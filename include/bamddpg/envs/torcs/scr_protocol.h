// The SCR ("Simulated Car Racing") UDP protocol between a TORCS robot and its client, both ends
// (shared/spec/scr-protocol.md). Messages are parsed by key, never by position, and unknown keys are
// skipped, so servers that order fields differently or add some (a pose, say) still work.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace bamddpg {

constexpr int kScrTrackSensors = 19;
constexpr int kScrOpponentSectors = 36;
constexpr int kScrFocusSensors = 5;
// The protocol's speeds are in km/h; ScrSensors holds them in m/s (REP 103), converted once where
// a packet is parsed or formatted, so that the core, the ROS messages and the logs share one unit
// and a CarState carries exactly the values the in-process environment sees.
constexpr double kKmhPerMs = 3.6;
// Typical packets are under 1000 bytes; anything beyond this is refused as malformed.
constexpr std::size_t kScrMaxPacketBytes = 4096;
// Larger magnitudes are refused: no sensor or command comes near it, and 1e300 would become inf
// in a float. Numbers are read and written in the C locale's form whatever the process's locale.
constexpr double kScrMaxMagnitude = 1e9;
// A command holds for at most this many more ticks (ScrCommand::hold): 20 s of racing.
constexpr int kScrMaxHold = 1000;
// m: the reach of the track, focus and opponent range finders (a reading of 200: nothing within it).
constexpr double kScrRayRange = 200.0;

struct ScrSensors {
  double angle = 0;         // rad, track direction minus car heading
  double cur_lap_time = 0;  // s (negative before the start signal)
  double damage = 0;
  double dist_from_start = 0;  // m along the track
  double dist_raced = 0;       // m since the start
  double fuel = 0;             // l
  int gear = 0;
  double last_lap_time = 0;  // s, 0 before the first lap is complete
  std::array<double, kScrOpponentSectors> opponents{};
  int race_pos = 1;
  double rpm = 0;
  double speed_x = 0, speed_y = 0, speed_z = 0;  // m/s along the car's axes (km/h on the wire)
  std::array<double, kScrTrackSensors> track{};  // m to the edge per init angle; -1 off track
  double track_pos = 0;                          // 0 on the axis, +-1 at the edges
  std::array<double, 4> wheel_spin_vel{};        // rad/s
  double z = 0;                                  // m above the track surface
  std::array<double, kScrFocusSensors> focus{};
  // Optional extension: the car's pose in the track's frame (m, m, rad), for tf and odometry.
  bool has_pose = false;
  double x = 0, y = 0, yaw = 0;
  // Optional extension: the simulator's clock since the race began (s). Robots are called every
  // 0.02 s nominally, but TORCS's 2 ms physics steps make some intervals 0.022 s.
  bool has_sim_time = false;
  double sim_time = 0;
};

// Speeds (km/h) above which the automatic gearbox shifts from gear k + 1 to k + 2, ascending.
constexpr int kScrUpshifts = 5;
using UpshiftSpeeds = std::array<double, kScrUpshifts>;
// The usual client's thresholds: 50/80/110/140/170 km/h, whatever the car. In car1-trb1 they
// shift at 5000-5700 rpm, where its engine gives about half its power (it peaks near 9000).
constexpr UpshiftSpeeds kStandardUpshifts{50, 80, 110, 140, 170};
// car1-trb1's speeds at 9000 rpm, just under its 9152 rpm limiter, in gears 1-5 (ratios 3.0, 1.9,
// 1.4, 1.1, 0.9; final drive 4.5; 0.331 m wheels): each gear is used up to where the next one
// gives more power (its torque peaks at 8000 rpm and falls only 14 % by 9000).
constexpr UpshiftSpeeds kCar1Trb1RpmUpshifts{83, 131, 178, 227, 277};
// True when the speeds are finite, positive and ascending.
bool upshiftsValid(const UpshiftSpeeds& upshifts);

// Gear for a speed (m/s): 1, plus one for each threshold the speed is above (1..6).
int automaticGear(double speed, const UpshiftSpeeds& upshifts = kStandardUpshifts);

// The automatic gearbox a policy drives with: where it shifts up, and how far below that it
// shifts back down.
struct Gearbox {
  UpshiftSpeeds upshifts = kStandardUpshifts;
  // km/h, >= 0: from the car's gear it shifts down only below that gear's upshift speed less
  // this. Without it a car whose speed sits at a threshold (an upshift loses speed for the shift's
  // 0.15 s; at 9000 rpm a gear is near its limiter) shifts up and down for as long as it stays there.
  double downshift_margin = 0.0;
  // The gear for `speed` (m/s) from `current_gear`, the car's as its sensors read (0: none yet).
  // With a margin of 0 it is automaticGear(speed, upshifts) whatever the current gear.
  int gear(double speed, int current_gear) const;
  // Finite, positive, ascending upshifts and a finite margin >= 0; validate() throws
  // std::invalid_argument naming what is wrong.
  bool valid() const;
  void validate() const;
};

struct ScrCommand {
  double accel = 0;   // [0, 1]
  double brake = 0;   // [0, 1]
  int gear = 1;       // -1..6
  double steer = 0;   // [-1, 1], +1 full left
  double clutch = 0;  // [0, 1]
  double focus = 0;   // degrees, [-90, 90]
  bool meta = false;  // true asks the server to restart the race
  // Extension of our robot module (other servers skip the key; sent only when > 0): the server
  // drives this many more ticks with this command itself, without waiting for an answer, each
  // in the gear `gearbox` gives its own packet's speed and gear, as a client repeating the
  // command would. A client holding an action then waits for one packet per tick only.
  int hold = 0;
  // Extension, sent with `hold`, each part only when not the standard one: the gearbox of the
  // held ticks' automatic gears.
  Gearbox gearbox;
};

enum class ScrServerMessage { kSensors, kIdentified, kRestart, kShutdown };

class ScrParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The reference client's default track-sensor angles, -90 to 90 degrees.
std::array<double, kScrTrackSensors> defaultScrTrackAngles();

// Client side. Throws ScrParseError naming the problem (empty, oversized, unbalanced, a missing
// sensor, a wrong count, a non-number, a non-finite or out-of-range value); `sensors` is only
// written on success. Unknown groups are skipped.
ScrServerMessage parseScrServerMessage(const char* data, std::size_t size, ScrSensors& sensors);
std::string formatScrInit(const std::string& id, const std::array<double, kScrTrackSensors>& angles_deg);
// Clamps every field to its range (the reference server does not).
std::string formatScrCommand(const ScrCommand& command);

// Server side (our TORCS robot and the test server). A client's init: true when `data` starts with
// `id` followed by "(init"; unparsable or missing angles fall back to -90 + 10 i degrees, as the
// reference server's do (not to the reference client's defaults).
bool parseScrInit(const char* data, std::size_t size, const std::string& id,
                  std::array<double, kScrTrackSensors>& angles_deg);
// A client's command, read as the reference server reads it: any key order, unknown keys
// skipped, a key's first value used, missing fields at the protocol's defaults. Throws
// ScrParseError on a malformed packet or a value that is not a number or out of range.
ScrCommand parseScrCommand(const char* data, std::size_t size);
std::string formatScrSensors(const ScrSensors& sensors);

}  // namespace bamddpg
