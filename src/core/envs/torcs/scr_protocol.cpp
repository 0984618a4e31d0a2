#include "bamddpg/envs/torcs/scr_protocol.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <vector>

namespace bamddpg {

namespace {

// A group's values; `numeric` is false when one of them is not a number, which only matters
// for the keys a parser reads (an unknown key of any form is skipped, as the reference does).
struct Group {
  std::vector<double> values;
  bool numeric = true;
  bool in_range = true;
};
using Groups = std::map<std::string, Group>;

[[noreturn]] void fail(const std::string& what) { throw ScrParseError("SCR packet: " + what); }

// Locale-independent: a process that set a German locale would otherwise read and write "0,5".
// Accepts what strtod does in the C locale for the protocol's numbers (a leading '+', "1.000").
bool parseNumber(const char* begin, const char* end, double& value) {
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value, std::chars_format::general);
  return result.ec == std::errc() && result.ptr == end;
}

void appendNumber(std::string& out, double value, int precision) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, precision);
  out.append(buffer, result.ptr);
}

// Splits "(key v1 v2)(key v)..." into groups. Anything outside parentheses but white space (and
// a trailing NUL) is an error.
Groups splitGroups(const char* data, std::size_t size) {
  if (size == 0) fail("empty");
  if (size > kScrMaxPacketBytes) fail("oversized (" + std::to_string(size) + " bytes)");
  while (size > 0 && (data[size - 1] == '\0' || std::isspace(static_cast<unsigned char>(data[size - 1])))) --size;
  Groups groups;
  std::size_t i = 0;
  while (i < size) {
    if (std::isspace(static_cast<unsigned char>(data[i]))) {
      ++i;
      continue;
    }
    if (data[i] != '(') fail("unexpected character at byte " + std::to_string(i));
    const char* close = static_cast<const char*>(std::memchr(data + i, ')', size - i));
    if (close == nullptr) fail("unbalanced parenthesis (truncated?)");
    const std::string body(data + i + 1, close);
    if (body.find('(') != std::string::npos) fail("nested parenthesis");
    const char* p = body.c_str();
    while (std::isspace(static_cast<unsigned char>(*p))) ++p;
    const char* key_end = p;
    while (*key_end != '\0' && !std::isspace(static_cast<unsigned char>(*key_end))) ++key_end;
    const std::string key(p, key_end);
    if (key.empty()) fail("a group without a key");
    Group group;
    for (p = key_end; *p != '\0';) {
      while (std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (*p == '\0') break;
      const char* end = p;
      while (*end != '\0' && !std::isspace(static_cast<unsigned char>(*end))) ++end;
      double v = 0.0;
      if (!parseNumber(p, end, v)) {
        group.numeric = false;
      } else if (!(std::abs(v) <= kScrMaxMagnitude)) {  // also NaN and inf
        group.in_range = false;
      } else {
        group.values.push_back(v);
      }
      p = end;
    }
    groups[key] = std::move(group);
    i = static_cast<std::size_t>(close - data) + 1;
  }
  if (groups.empty()) fail("no data");
  return groups;
}

// A read key's values must all be numbers within kScrMaxMagnitude.
const std::vector<double>& numbersOf(const char* key, const Group& g) {
  if (!g.numeric) fail(std::string("'") + key + "' holds a value that is not a number");
  if (!g.in_range) fail(std::string("'") + key + "' holds a non-finite or out-of-range value");
  return g.values;
}

// A key's values, refused unless they are `count` numbers within kScrMaxMagnitude.
const std::vector<double>& need(const Groups& groups, const char* key, std::size_t count) {
  const auto it = groups.find(key);
  if (it == groups.end()) fail(std::string("missing '") + key + "'");
  const Group& g = it->second;
  numbersOf(key, g);
  if (g.values.size() != count) {
    fail(std::string("'") + key + "' has " + std::to_string(g.values.size()) + " values, expected " +
         std::to_string(count));
  }
  return g.values;
}

template <std::size_t N>
void copyInto(const std::vector<double>& from, std::array<double, N>& to) {
  std::copy(from.begin(), from.end(), to.begin());
}

bool isControl(const char* data, std::size_t size, const char* word) {
  const std::size_t n = std::strlen(word);
  if (size < n || std::memcmp(data, word, n) != 0) return false;
  for (std::size_t i = n; i < size; ++i) {
    if (data[i] != '\0' && !std::isspace(static_cast<unsigned char>(data[i]))) return false;
  }
  return true;
}

void appendGroup(std::string& out, const char* key, const double* values, std::size_t count) {
  out += '(';
  out += key;
  for (std::size_t i = 0; i < count; ++i) {
    out += ' ';
    appendNumber(out, values[i], 9);
  }
  out += ')';
}

void appendGroup(std::string& out, const char* key, double value) { appendGroup(out, key, &value, 1); }

// The protocol's sensor groups, in the reference server's order: the one list that both parsing
// and formatting walk. `visit(key, field)` is called with a double, an int or an array field.
template <typename Sensors, typename Visit>
void forEachSensor(Sensors& s, Visit&& visit) {
  visit("angle", s.angle);
  visit("curLapTime", s.cur_lap_time);
  visit("damage", s.damage);
  visit("distFromStart", s.dist_from_start);
  visit("distRaced", s.dist_raced);
  visit("fuel", s.fuel);
  visit("gear", s.gear);
  visit("lastLapTime", s.last_lap_time);
  visit("opponents", s.opponents);
  visit("racePos", s.race_pos);
  visit("rpm", s.rpm);
  visit("speedX", s.speed_x);  // km/h here: see kmhToMs / msToKmh
  visit("speedY", s.speed_y);
  visit("speedZ", s.speed_z);
  visit("track", s.track);
  visit("trackPos", s.track_pos);
  visit("wheelSpinVel", s.wheel_spin_vel);
  visit("z", s.z);
  visit("focus", s.focus);
}

// Reads one group into a field of the matching kind.
struct GroupReader {
  const Groups& groups;
  void operator()(const char* key, double& field) const { field = need(groups, key, 1)[0]; }
  void operator()(const char* key, int& field) const { field = static_cast<int>(std::lround(need(groups, key, 1)[0])); }
  template <std::size_t N>
  void operator()(const char* key, std::array<double, N>& field) const {
    copyInto(need(groups, key, N), field);
  }
};

// Appends one field as a group.
struct GroupWriter {
  std::string& out;
  void operator()(const char* key, double field) const { appendGroup(out, key, field); }
  void operator()(const char* key, int field) const { appendGroup(out, key, static_cast<double>(field)); }
  template <std::size_t N>
  void operator()(const char* key, const std::array<double, N>& field) const {
    appendGroup(out, key, field.data(), N);
  }
};

// The speeds between the wire's km/h and ScrSensors' m/s.
void kmhToMs(ScrSensors& s) {
  s.speed_x /= kKmhPerMs;
  s.speed_y /= kKmhPerMs;
  s.speed_z /= kKmhPerMs;
}

ScrSensors msToKmh(ScrSensors s) {
  s.speed_x *= kKmhPerMs;
  s.speed_y *= kKmhPerMs;
  s.speed_z *= kKmhPerMs;
  return s;
}

bool downshiftMarginValid(double margin) { return std::isfinite(margin) && margin >= 0.0; }

}  // namespace

std::array<double, kScrTrackSensors> defaultScrTrackAngles() {
  return {-90, -75, -60, -45, -30, -20, -15, -10, -5, 0, 5, 10, 15, 20, 30, 45, 60, 75, 90};
}

ScrServerMessage parseScrServerMessage(const char* data, std::size_t size, ScrSensors& sensors) {
  if (isControl(data, size, "***identified***")) return ScrServerMessage::kIdentified;
  if (isControl(data, size, "***restart***")) return ScrServerMessage::kRestart;
  if (isControl(data, size, "***shutdown***")) return ScrServerMessage::kShutdown;
  const Groups g = splitGroups(data, size);
  ScrSensors s;
  forEachSensor(s, GroupReader{g});
  kmhToMs(s);
  if (g.count("x") && g.count("y") && g.count("yaw")) {  // our robot's extra groups
    s.has_pose = true;
    s.x = need(g, "x", 1)[0];
    s.y = need(g, "y", 1)[0];
    s.yaw = need(g, "yaw", 1)[0];
  }
  if (g.count("simTime")) {
    s.has_sim_time = true;
    s.sim_time = need(g, "simTime", 1)[0];
  }
  sensors = s;
  return ScrServerMessage::kSensors;
}

std::string formatScrInit(const std::string& id, const std::array<double, kScrTrackSensors>& angles_deg) {
  std::string out = id + "(init";
  for (double a : angles_deg) {
    out += ' ';
    appendNumber(out, a, 6);
  }
  return out + ")";
}

std::string formatScrCommand(const ScrCommand& c) {
  std::string out;
  appendGroup(out, "accel", std::clamp(c.accel, 0.0, 1.0));
  appendGroup(out, "brake", std::clamp(c.brake, 0.0, 1.0));
  appendGroup(out, "gear", std::clamp(c.gear, -1, 6));
  appendGroup(out, "steer", std::clamp(c.steer, -1.0, 1.0));
  appendGroup(out, "clutch", std::clamp(c.clutch, 0.0, 1.0));
  appendGroup(out, "focus", std::clamp(c.focus, -90.0, 90.0));
  appendGroup(out, "meta", c.meta ? 1.0 : 0.0);
  if (c.hold > 0) {
    appendGroup(out, "hold", std::min(c.hold, kScrMaxHold));
    const Gearbox& g = c.gearbox;
    if (g.upshifts != kStandardUpshifts) appendGroup(out, "upshift", g.upshifts.data(), g.upshifts.size());
    if (g.downshift_margin > 0) appendGroup(out, "downshift", g.downshift_margin);
  }
  return out;
}

bool parseScrInit(const char* data, std::size_t size, const std::string& id,
                  std::array<double, kScrTrackSensors>& angles_deg) {
  const std::string prefix = id + "(init";
  if (size < prefix.size() || std::memcmp(data, prefix.data(), prefix.size()) != 0) return false;
  // The reference server's angles for an init it cannot read: every 10 degrees from -90.
  for (int i = 0; i < kScrTrackSensors; ++i) angles_deg[static_cast<size_t>(i)] = -90.0 + 10.0 * i;
  try {
    const Groups g = splitGroups(data + id.size(), size - id.size());
    const auto it = g.find("init");
    if (it != g.end() && it->second.numeric && it->second.in_range && it->second.values.size() == kScrTrackSensors) {
      std::copy(it->second.values.begin(), it->second.values.end(), angles_deg.begin());
    }
  } catch (const ScrParseError&) {
    // Unparsable angles: keep the fallback, as the reference server does.
  }
  return true;
}

ScrCommand parseScrCommand(const char* data, std::size_t size) {
  const Groups g = splitGroups(data, size);
  ScrCommand c;
  // As the reference server: a key's first value counts (clients send "(focus -90 -45 0 45 90)"),
  // a missing or empty key keeps the default; a value that is no number, or is out of range, is
  // refused, so a garbled command is counted rather than driven.
  auto one = [&](const char* key, double fallback) {
    const auto it = g.find(key);
    if (it == g.end()) return fallback;
    const std::vector<double>& values = numbersOf(key, it->second);
    return values.empty() ? fallback : values.front();
  };
  c.accel = one("accel", 0.0);
  c.brake = one("brake", 0.0);
  c.gear = static_cast<int>(std::lround(one("gear", 1.0)));
  c.steer = one("steer", 0.0);
  c.clutch = one("clutch", 0.0);
  c.focus = one("focus", 0.0);
  c.meta = one("meta", 0.0) >= 0.5;
  c.hold = static_cast<int>(std::clamp(std::lround(one("hold", 0.0)), 0L, static_cast<long>(kScrMaxHold)));
  const auto upshift = g.find("upshift");
  if (upshift != g.end()) {
    const std::vector<double>& values = numbersOf("upshift", upshift->second);
    if (values.size() != c.gearbox.upshifts.size()) throw ScrParseError("'upshift' needs 5 speeds");
    std::copy(values.begin(), values.end(), c.gearbox.upshifts.begin());
    if (!upshiftsValid(c.gearbox.upshifts)) throw ScrParseError("'upshift' speeds are not positive and ascending");
  }
  c.gearbox.downshift_margin = one("downshift", 0.0);
  if (!downshiftMarginValid(c.gearbox.downshift_margin)) throw ScrParseError("'downshift' margin is not a number >= 0");
  return c;
}

bool upshiftsValid(const UpshiftSpeeds& upshifts) {
  double below = 0.0;
  for (double speed : upshifts) {
    if (!std::isfinite(speed) || !(speed > below)) return false;
    below = speed;
  }
  return true;
}

int automaticGear(double speed, const UpshiftSpeeds& upshifts) {
  const double speed_kmh = speed * kKmhPerMs;
  int gear = 1;
  for (double threshold : upshifts) gear += speed_kmh > threshold ? 1 : 0;
  return gear;
}

int Gearbox::gear(double speed, int current_gear) const {
  int gear = automaticGear(speed, upshifts);
  const double speed_kmh = speed * kKmhPerMs;
  // gear < 6 here: upshifts[gear - 1] is the speed that would take it one up.
  while (gear < current_gear && speed_kmh > upshifts[static_cast<size_t>(gear - 1)] - downshift_margin) ++gear;
  return gear;
}

bool Gearbox::valid() const { return upshiftsValid(upshifts) && downshiftMarginValid(downshift_margin); }

void Gearbox::validate() const {
  if (!upshiftsValid(upshifts)) {
    throw std::invalid_argument("upshift speeds must be 5 finite, positive, ascending speeds (km/h)");
  }
  if (!downshiftMarginValid(downshift_margin)) {
    throw std::invalid_argument("the downshift margin must be a number >= 0 (km/h)");
  }
}

std::string formatScrSensors(const ScrSensors& s) {
  std::string out;
  out.reserve(1024);
  const ScrSensors wire = msToKmh(s);
  forEachSensor(wire, GroupWriter{out});
  if (s.has_pose) {
    appendGroup(out, "x", s.x);
    appendGroup(out, "y", s.y);
    appendGroup(out, "yaw", s.yaw);
  }
  if (s.has_sim_time) appendGroup(out, "simTime", s.sim_time);
  return out;
}

}  // namespace bamddpg
