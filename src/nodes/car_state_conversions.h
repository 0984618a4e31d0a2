// CarState <-> the core's ScrSensors, and commands. The message is in REP 103 units (m/s), the protocol and
// the core's task in the simulator's (km/h).
#pragma once

#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/envs/scr_protocol.h"

namespace bamddpg {
namespace nodes {

constexpr double kKmhPerMs = 3.6;

void toMessage(const ScrSensors& sensors, CarState& state);
ScrSensors fromMessage(const CarState& state);
// The car_command answering `answering` (same race and step) with steer, throttle and brake of
// `command` (the bridge chooses the gear).
CarCommand toCommand(const ScrCommand& command, const CarState& answering);

}  // namespace nodes
}  // namespace bamddpg
