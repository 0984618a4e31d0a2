# One stored experience (s, a, r, s', terminal), as it entered the replay buffer.
std_msgs/Header header
uint32 env
float32[] state
float32[] action
float32 reward
float32[] next_state
bool terminal
