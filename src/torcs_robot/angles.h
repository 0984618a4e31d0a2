// Angles as the SCR sensors report them.
#pragma once

#include <cmath>
#include <limits>

namespace bamddpg {
namespace torcs_robot {

// Into [-pi, pi] for any double: a loop of subtractions would never end on an infinite or huge
// yaw. A non-finite angle becomes NaN, which the client refuses as a broken packet.
inline double normalisedAngle(double a) {
  if (!std::isfinite(a)) return std::numeric_limits<double>::quiet_NaN();
  if (a >= -M_PI && a <= M_PI) return a;
  // One turn off, the usual case: the same subtraction as always, so races stay bit for bit.
  if (a > M_PI && a - 2.0 * M_PI <= M_PI) return a - 2.0 * M_PI;
  if (a < -M_PI && a + 2.0 * M_PI >= -M_PI) return a + 2.0 * M_PI;
  return std::remainder(a, 2.0 * M_PI);
}

}  // namespace torcs_robot
}  // namespace bamddpg
