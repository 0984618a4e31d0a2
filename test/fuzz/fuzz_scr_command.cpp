// libFuzzer harness: the server side's reading of a client's command (our robot module's parser).
// A packet is either refused with ScrParseError or read into finite values within the parser's
// bound (the reference server does not clamp; our format does), and what we would send for that
// command reads back and formats to the same text.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "bamddpg/envs/torcs/scr_protocol.h"

namespace {
void require(bool ok) {
  if (!ok) std::abort();
}
bool bounded(double v) { return std::isfinite(v) && std::fabs(v) <= bamddpg::kScrMaxMagnitude; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bamddpg::ScrCommand command;
  try {
    command = bamddpg::parseScrCommand(reinterpret_cast<const char*>(data), size);
  } catch (const bamddpg::ScrParseError&) {
    return 0;
  }
  require(bounded(command.accel) && bounded(command.brake) && bounded(command.steer) && bounded(command.clutch));
  require(bounded(command.focus) && std::abs(command.gear) <= bamddpg::kScrMaxMagnitude);
  const std::string text = bamddpg::formatScrCommand(command);
  const bamddpg::ScrCommand again = bamddpg::parseScrCommand(text.data(), text.size());
  const std::string twice = bamddpg::formatScrCommand(again);
  require(text == twice);
  return 0;
}
