# A TORCS training run's settings (with config/torcs_policy.yaml), the only place of their
# defaults: trainer_node and evaluator_node read them as parameters, bamddpg_torcs_experiment from
# here with flags on top (a rostest checks both read the same). docs/design.md says how they were
# chosen; config/paper.yaml and config/racing.yaml go over them.
task: torcs              # the environments: torcs_bridge_node per namespace
members: 3
envs: 3                  # 1: members take turns per episode; N = members: member k drives env k
episodes: 300
seed: 1
threads: 0               # 0: one per core, at most one per member
actor_hidden: [128, 128]
critic_hidden: [128, 128]
actor_learning_rate: 1.0e-4
critic_learning_rate: 1.0e-3
gamma: 0.99
tau: 0.005
batch_size: 64
actor_preactivation_penalty: 0.01 # x mean |z|^2 in the actor's loss, z before tanh (keeps it from saturating)
actor_smoothness: 0.0             # x mean |mu(s) - mu(s')|^2 in the actor's loss (smooth actions)
# TD3's additions per member (docs/experiments/seed_sweeps.md: what helped): two critics and the smaller target value,
# N(0, target_noise) clipped to +-target_noise_clip on the target action, the actor stepping once
# per policy_delay critic steps.
twin_critics: true
target_noise: 0.2
target_noise_clip: 0.5
policy_delay: 2
policy_average_rate: 0.0   # > 0: each member's policy is its actor averaged, average += this x (actor - average)
                           # after every actor step; the online actor explores and learns (0: the actor itself)
replay_capacity: 100000
subsample_ratio: 0.5     # m/n of the m-out-of-n bootstrap; 1 = plain DDPG replay
warmup_transitions: 1000
updates_per_step: 1      # updates of every member per environment step (Algorithm 1: 1)
n_step: 1                # rewards per stored transition: the critic's target bootstraps n steps on (Algorithm 1: 1)
# Ornstein-Uhlenbeck per action, fresh each episode, in the actor's [-1, 1], centred on the
# actor's own action (mu 0): a mean offset leaves the actor's own actions unexplored.
noise_steer_theta: 0.6
noise_steer_mu: 0.0
noise_steer_sigma: 0.3
noise_throttle_theta: 1.0
noise_throttle_mu: 0.0
noise_throttle_sigma: 0.1
noise_brake_theta: 1.0
noise_brake_mu: 0.0
noise_brake_sigma: 0.05
noise_decay: 0.99        # sigma x this after every episode ...
min_noise_scale: 0.1     # ... down to this fraction of its start value
brake_keep_probability: 1.0  # exploring, the actor's brake acts in this share of steps, else released
brake_pulse_probability: 0.0 # exploring, a full-brake pulse begins in this share of steps (x the noise's decay) ...
brake_pulse_steps: 5         # ... and holds the brake at full for this many steps
# The task (eq. 14 and the episode's end); action_repeat is in torcs_policy.yaml.
reward: eq14             # eq14: the paper's; progress: v cos(angle); distance: the track's length covered per
                         # tick, as km/h (both less reward_center_penalty v |trackPos|)
reward_center_penalty: 0.0  # progress and distance
reward_scale: 0.0025     # learning reward = the reward summed over a step's ticks x this
reward_alpha: 120.0
reward_beta: 180.0
max_steps: 5000          # control steps per episode
no_progress_steps: 25    # end when the car covered less than min_progress m in this many steps
min_progress: 2.0
track: road/aalborg      # the training track (trainer_node: train_torcs.launch track:=, as its bridges')
eval_tracks: [paper]     # after training, Tables 4-6 on these: paper (Aalborg, CG1, CG2), road (all 21)
                         # or category/name items ([]: skip)
eval_steps: 5000         # control steps per drive (the paper's 5000), the time limit with eval_laps
eval_laps: 0             # > 0: a drive ends after this many laps
check_every: 9           # episodes: then a lap check of the training track (one lap, no noise) and a
                         # full checkpoint (run.ckpt, with the replay: resume:=true goes on from it);
                         # 0: one chunk, no lap checks
keep_rule: most_members  # which passed check is best_actors.ckpt: latest, fastest, most_members
keep_partial: false      # true: until a check laps every training track, best_actors.ckpt is the one
                         # lapping the most of them (of equals the latest)
minutes: 0.0             # wall-time budget over all resumes (0: none; episodes still bound it)
step_budget: 0           # environment steps over all resumes: training stops at the first check after them (0: none)
resume: false            # true: go on from output_dir's run.ckpt
accept_changed_settings: false  # resume: go on with settings other than the run's settings.yaml (else refused)
force: false             # true: start over in an output_dir that holds a run (else refused)
step_timeout: 30.0       # s to wait for a packet before giving up
bridges_in_trainer: false  # true: the bridges run in trainer_node's process (train_torcs.launch
                         # bridges_in_trainer:=true): steps pass within it, faster; a failing bridge
                         # then ends the trainer too
publish_transitions: false
wait_for_recorder: false # true: start only once rosbag record subscribed (train_torcs.launch record:=true)
