// The SCR sensors of a car, computed from the simulator's state (inside TORCS).
#pragma once

#include <raceman.h>
#include <robottools.h>

#include <array>

#include "bamddpg/envs/torcs/scr_protocol.h"

namespace bamddpg {
namespace torcs_robot {

constexpr double kSensorRange = 200.0;  // m, for track edges, focus and opponents

// Fills every sensor. Track-sensor and focus angles are in degrees, clockwise positive from the
// car's axis (the SCR convention: the default -90..90 sweeps from the left to the right side);
// `focus_deg` outside [-90, 90] makes the focus sensors -1, as the reference server does.
void computeSensors(const tCarElt* car, const tSituation* situation,
                    const std::array<double, kScrTrackSensors>& track_angles_deg, double focus_deg,
                    ScrSensors& sensors);

}  // namespace torcs_robot
}  // namespace bamddpg
