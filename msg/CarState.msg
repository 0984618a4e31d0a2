# One SCR sensor packet of one TORCS car, in REP 103 units (m, s, rad, m/s). The SCR parser
# converts the protocol's km/h; everything else is as the simulator computes it.
std_msgs/Header header      # stamp: simulated time, running on across races; frame_id: the car
uint32 race                 # races since the bridge started; a restart begins a new one
uint32 step                 # packets since this race's identification; the command for it carries it
float64 angle               # rad, track direction minus car heading
float64 cur_lap_time        # s, negative before the start signal
float64 damage
float64 dist_from_start     # m along the track
float64 dist_raced          # m since the start
float64 fuel                # l
int32 gear                  # -1..6
float64 last_lap_time       # s, 0 before the first completed lap
float64[36] opponents       # m to the closest opponent in each 10-degree sector (200: none)
int32 race_pos
float64 rpm
float64 speed_x             # m/s along the car's heading
float64 speed_y             # m/s to its left
float64 speed_z             # m/s up
float64[19] track           # m to the track edge along each configured angle; -1 off track
float64 track_pos           # 0 on the axis, +1 on the left edge, -1 on the right
float64[4] wheel_spin_vel   # rad/s: front left, front right, rear left, rear right
float64 z                   # m of the car's centre above the track surface
float64[5] focus            # m along the focus direction; -1 when not available
bool has_pose               # the server sent the pose extension
float64 x                   # m, the car in the track's frame
float64 y                   # m
float64 yaw                 # rad
bool has_sim_time           # the server sent the simTime extension
float64 sim_time            # s, the simulator's race clock (negative on the grid before the start)
