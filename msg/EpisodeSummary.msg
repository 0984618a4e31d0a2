# One finished training or evaluation episode.
std_msgs/Header header
uint32 env          # environment index (namespace envN)
uint32 member       # the acting subpolicy (0-based)
uint32 episode
uint32 steps
float64 total_reward
bool success
float64 wall_time   # s since training started
float64 sim_time    # s of simulated time in this episode (steps * dt)
