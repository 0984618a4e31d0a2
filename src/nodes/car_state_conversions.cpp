#include "car_state_conversions.h"

#include <algorithm>

namespace bamddpg {
namespace nodes {

void toMessage(const ScrSensors& s, CarState& m) {
  m.angle = s.angle;
  m.cur_lap_time = s.cur_lap_time;
  m.damage = s.damage;
  m.dist_from_start = s.dist_from_start;
  m.dist_raced = s.dist_raced;
  m.fuel = s.fuel;
  m.gear = s.gear;
  m.last_lap_time = s.last_lap_time;
  std::copy(s.opponents.begin(), s.opponents.end(), m.opponents.begin());
  m.race_pos = s.race_pos;
  m.rpm = s.rpm;
  m.speed_x = s.speed_x / kKmhPerMs;
  m.speed_y = s.speed_y / kKmhPerMs;
  m.speed_z = s.speed_z / kKmhPerMs;
  std::copy(s.track.begin(), s.track.end(), m.track.begin());
  m.track_pos = s.track_pos;
  std::copy(s.wheel_spin_vel.begin(), s.wheel_spin_vel.end(), m.wheel_spin_vel.begin());
  m.z = s.z;
  std::copy(s.focus.begin(), s.focus.end(), m.focus.begin());
  m.has_pose = s.has_pose;
  m.x = s.x;
  m.y = s.y;
  m.yaw = s.yaw;
  m.has_sim_time = s.has_sim_time;
  m.sim_time = s.sim_time;
}

ScrSensors fromMessage(const CarState& m) {
  ScrSensors s;
  s.angle = m.angle;
  s.cur_lap_time = m.cur_lap_time;
  s.damage = m.damage;
  s.dist_from_start = m.dist_from_start;
  s.dist_raced = m.dist_raced;
  s.fuel = m.fuel;
  s.gear = m.gear;
  s.last_lap_time = m.last_lap_time;
  std::copy(m.opponents.begin(), m.opponents.end(), s.opponents.begin());
  s.race_pos = m.race_pos;
  s.rpm = m.rpm;
  s.speed_x = m.speed_x * kKmhPerMs;
  s.speed_y = m.speed_y * kKmhPerMs;
  s.speed_z = m.speed_z * kKmhPerMs;
  std::copy(m.track.begin(), m.track.end(), s.track.begin());
  s.track_pos = m.track_pos;
  std::copy(m.wheel_spin_vel.begin(), m.wheel_spin_vel.end(), s.wheel_spin_vel.begin());
  s.z = m.z;
  std::copy(m.focus.begin(), m.focus.end(), s.focus.begin());
  s.has_pose = m.has_pose;
  s.x = m.x;
  s.y = m.y;
  s.yaw = m.yaw;
  s.has_sim_time = m.has_sim_time;
  s.sim_time = m.sim_time;
  return s;
}

}  // namespace nodes
}  // namespace bamddpg
