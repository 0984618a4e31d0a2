#include "car_state_conversions.h"

#include <algorithm>
#include <type_traits>

namespace bamddpg {
namespace nodes {

namespace {

// Copies a number or a fixed-size array (std::array and the message's boost::array) either way.
struct Assign {
  template <typename From, typename To>
  void operator()(const From& from, To& to) const {
    if constexpr (std::is_arithmetic_v<From>) {
      to = static_cast<To>(from);
    } else {
      std::copy(from.begin(), from.end(), to.begin());
    }
  }
};

// The one list of the fields: the core's sensors are in the message's units already.
template <typename Sensors, typename State, typename Copy>
void eachField(Sensors& s, State& m, Copy copy) {
  copy(s.angle, m.angle);
  copy(s.cur_lap_time, m.cur_lap_time);
  copy(s.damage, m.damage);
  copy(s.dist_from_start, m.dist_from_start);
  copy(s.dist_raced, m.dist_raced);
  copy(s.fuel, m.fuel);
  copy(s.gear, m.gear);
  copy(s.last_lap_time, m.last_lap_time);
  copy(s.opponents, m.opponents);
  copy(s.race_pos, m.race_pos);
  copy(s.rpm, m.rpm);
  copy(s.speed_x, m.speed_x);
  copy(s.speed_y, m.speed_y);
  copy(s.speed_z, m.speed_z);
  copy(s.track, m.track);
  copy(s.track_pos, m.track_pos);
  copy(s.wheel_spin_vel, m.wheel_spin_vel);
  copy(s.z, m.z);
  copy(s.focus, m.focus);
  copy(s.has_pose, m.has_pose);
  copy(s.x, m.x);
  copy(s.y, m.y);
  copy(s.yaw, m.yaw);
  copy(s.has_sim_time, m.has_sim_time);
  copy(s.sim_time, m.sim_time);
}

}  // namespace

void toMessage(const ScrSensors& s, CarState& m) {
  eachField(s, m, [](const auto& from, auto& to) { Assign()(from, to); });
}

ScrSensors fromMessage(const CarState& m) {
  ScrSensors s;
  eachField(s, m, [](auto& to, const auto& from) { Assign()(from, to); });
  return s;
}

CarCommand toCommand(const ScrCommand& command, const CarState& answering) {
  CarCommand c;
  c.header.stamp = answering.header.stamp;
  c.race = answering.race;
  c.step = answering.step;
  c.steer = command.steer;
  c.throttle = command.accel;
  c.brake = command.brake;
  const Gearbox& gearbox = command.gearbox;
  if (gearbox.upshifts != kStandardUpshifts) c.upshift_kmh.assign(gearbox.upshifts.begin(), gearbox.upshifts.end());
  c.downshift_margin_kmh = gearbox.downshift_margin;
  return c;
}

}  // namespace nodes
}  // namespace bamddpg
