// CarState <-> the core's ScrSensors, and commands. Both hold REP 103 units (the SCR parser turns
// the protocol's km/h into m/s), so a state crosses the message unchanged, bit for bit.
#pragma once

#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "bamddpg/envs/torcs/scr_protocol.h"

namespace bamddpg {
namespace nodes {

void toMessage(const ScrSensors& sensors, CarState& state);
ScrSensors fromMessage(const CarState& state);
// The car_command answering `answering` (same race and step) with steer, throttle and brake of
// `command` (the bridge chooses the gear).
CarCommand toCommand(const ScrCommand& command, const CarState& answering);

}  // namespace nodes
}  // namespace bamddpg
