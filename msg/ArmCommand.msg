# A command for the 2D arm: joint velocities in [-1, 1]; each joint turns by action * dt rad.
std_msgs/Header header
float32[] action
uint32 step         # the observation step this answers (the lockstep simulator ignores others)
