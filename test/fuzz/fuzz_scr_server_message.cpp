// libFuzzer harness: the client side's reading of what a server sends (our bridge and in-process
// environment). A packet is refused with ScrParseError or read into finite values within the
// parser's bound; sensors read from it format and read back to the same text.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "bamddpg/envs/torcs/scr_protocol.h"

namespace {
void require(bool ok) {
  if (!ok) std::abort();
}
bool bounded(double v) { return std::isfinite(v) && std::fabs(v) <= bamddpg::kScrMaxMagnitude; }
template <typename Array>
bool allBounded(const Array& values) {
  for (double v : values) {
    if (!bounded(v)) return false;
  }
  return true;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bamddpg::ScrSensors sensors;
  bamddpg::ScrServerMessage kind;
  try {
    kind = bamddpg::parseScrServerMessage(reinterpret_cast<const char*>(data), size, sensors);
  } catch (const bamddpg::ScrParseError&) {
    return 0;
  }
  if (kind != bamddpg::ScrServerMessage::kSensors) return 0;
  require(bounded(sensors.angle) && bounded(sensors.speed_x) && bounded(sensors.speed_y) && bounded(sensors.speed_z));
  require(bounded(sensors.track_pos) && bounded(sensors.rpm) && bounded(sensors.dist_raced) && bounded(sensors.z));
  require(allBounded(sensors.track) && allBounded(sensors.opponents) && allBounded(sensors.focus));
  require(allBounded(sensors.wheel_spin_vel));
  require(!sensors.has_pose || (bounded(sensors.x) && bounded(sensors.y) && bounded(sensors.yaw)));
  const std::string text = bamddpg::formatScrSensors(sensors);
  bamddpg::ScrSensors again;
  try {
    require(bamddpg::parseScrServerMessage(text.data(), text.size(), again) == bamddpg::ScrServerMessage::kSensors);
  } catch (const bamddpg::ScrParseError&) {
    std::abort();  // what our test server would send for these sensors must be readable
  }
  require(bamddpg::formatScrSensors(again) == text);
  return 0;
}
