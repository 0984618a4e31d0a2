#include "scr_sensors.h"

#include "angles.h"

#include <algorithm>
#include <cmath>

namespace bamddpg {
namespace torcs_robot {

namespace {

bool onTrack(tTrackSeg*& hint, double x, double y) {
  tTrkLocPos p;
  RtTrackGlobal2Local(hint, static_cast<tdble>(x), static_cast<tdble>(y), &p, TR_LPOS_MAIN);
  hint = p.seg;  // the next sample is near this one: start the segment search here
  return p.toRight >= 0.0 && p.toLeft >= 0.0;
}

// Distance from (x, y) along `heading` (rad, counter-clockwise) to the first point off the track,
// up to the sensor range: 2 m steps, then bisection to about 2 mm.
double edgeDistance(tTrackSeg* seg, double x, double y, double heading) {
  constexpr double kStep = 2.0;
  const double dx = std::cos(heading), dy = std::sin(heading);
  tTrackSeg* hint = seg;
  double inside = 0.0;
  for (double d = kStep; d <= kSensorRange; d += kStep) {
    if (!onTrack(hint, x + d * dx, y + d * dy)) {
      double outside = d;
      tTrackSeg* bisect_hint = hint;
      for (int k = 0; k < 10; ++k) {
        const double mid = 0.5 * (inside + outside);
        if (onTrack(bisect_hint, x + mid * dx, y + mid * dy)) {
          inside = mid;
        } else {
          outside = mid;
        }
      }
      return inside;
    }
    inside = d;
  }
  return kSensorRange;
}

}  // namespace

void computeSensors(const tCarElt* const_car, const tSituation* situation,
                    const std::array<double, kScrTrackSensors>& track_angles_deg, double focus_deg, ScrSensors& s) {
  // TORCS's accessors take non-const pointers; nothing below writes through them.
  tCarElt* car = const_cast<tCarElt*>(const_car);
  tTrkLocPos pos = car->_trkPos;
  tTrackSeg* seg = pos.seg;
  const double yaw = car->_yaw;
  const double x = car->_pos_X, y = car->_pos_Y;

  s.angle = normalisedAngle(RtTrackSideTgAngleL(&pos) - yaw);
  s.cur_lap_time = car->_curLapTime;
  s.damage = car->_dammage;
  s.dist_from_start = car->_distFromStartLine;
  s.dist_raced = car->_distRaced;
  s.fuel = car->_fuel;
  s.gear = car->_gear;
  s.last_lap_time = car->_lastLapTime;
  s.race_pos = car->_pos;
  s.rpm = car->_enginerpm * 30.0 / M_PI;  // rad/s to revolutions per minute
  s.speed_x = car->_speed_x;              // m/s along the car's axes; the packet carries km/h
  s.speed_y = car->_speed_y;
  s.speed_z = car->_speed_z;
  s.track_pos = pos.toMiddle / (seg->width / 2.0);
  for (int i = 0; i < 4; ++i) s.wheel_spin_vel[static_cast<size_t>(i)] = car->_wheelSpinVel(i);
  s.z = car->_pos_Z - RtTrackHeightL(&pos);

  const bool off_track = std::abs(s.track_pos) > 1.0;
  for (int i = 0; i < kScrTrackSensors; ++i) {
    const double heading = yaw - track_angles_deg[static_cast<size_t>(i)] * M_PI / 180.0;
    s.track[static_cast<size_t>(i)] = off_track ? -1.0 : edgeDistance(seg, x, y, heading);
  }
  const bool focus_valid = !off_track && std::abs(focus_deg) <= 90.0;
  for (int i = 0; i < kScrFocusSensors; ++i) {
    const double heading = yaw - (focus_deg + (i - 2)) * M_PI / 180.0;
    s.focus[static_cast<size_t>(i)] = focus_valid ? edgeDistance(seg, x, y, heading) : -1.0;
  }

  // Nearest opponent per 10-degree sector, the 36 sectors clockwise from -pi to pi around the axis.
  s.opponents.fill(kSensorRange);
  for (int j = 0; j < situation->_ncars; ++j) {
    const tCarElt* other = situation->cars[j];
    if (other == const_car) continue;
    const double dx = other->_pos_X - x, dy = other->_pos_Y - y;
    const double distance = std::hypot(dx, dy);
    if (distance >= kSensorRange) continue;
    const double clockwise = -normalisedAngle(std::atan2(dy, dx) - yaw);
    const int sector = std::clamp(static_cast<int>((clockwise + M_PI) / (M_PI / 18.0)), 0, kScrOpponentSectors - 1);
    double& nearest = s.opponents[static_cast<size_t>(sector)];
    nearest = std::min(nearest, distance);
  }

  s.has_pose = true;
  s.x = x;
  s.y = y;
  s.yaw = yaw;
  s.has_sim_time = true;
  s.sim_time = situation->currentTime;
}

}  // namespace torcs_robot
}  // namespace bamddpg
