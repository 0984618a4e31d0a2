// libFuzzer harness: the server side's reading of a client's identification. Whatever arrives,
// the angles are the client's 19 finite ones within the parser's bound, or the reference
// server's fallback (-90 + 10 i).
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "bamddpg/envs/torcs/scr_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::array<double, bamddpg::kScrTrackSensors> angles{};
  if (!bamddpg::parseScrInit(reinterpret_cast<const char*>(data), size, "SCR", angles)) return 0;
  for (double a : angles) {
    if (!std::isfinite(a) || std::fabs(a) > bamddpg::kScrMaxMagnitude) std::abort();
  }
  return 0;
}
