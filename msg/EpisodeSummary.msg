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
# Learning during the episode (training only; 0 in evaluations):
float64 critic_loss   # the members' mean squared TD error over the episode's updates
float64 mean_q        # their mean Q(s, a) of the minibatches
float64 actor_q       # their mean actor objective Q(s, mu(s))
float64 noise_scale   # the exploration noise's sigma as a share of the configured one
uint64 replay_size    # transitions in the replay buffer
uint64 updates        # member updates so far, summed over the members
