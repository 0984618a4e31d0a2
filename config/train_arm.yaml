# An arm training run's settings, the only place of their defaults: trainer_node reads them as
# parameters, bamddpg_arm_experiment from here with flags on top (a rostest checks both read the same).
task: arm                # the environments: arm_sim_node per namespace
members: 3
envs: 1                  # 1: members take turns per episode; N = members: member k drives env k
episodes: 500
seed: 1
threads: 0               # 0: one per core, at most one per member
actor_hidden: [128, 128]
critic_hidden: [128, 128]
actor_learning_rate: 1.0e-3
critic_learning_rate: 1.0e-3
gamma: 0.95
tau: 0.01
batch_size: 64
actor_preactivation_penalty: 0.0  # x mean |z|^2 in the actor's loss, z before tanh (keeps it from saturating)
actor_smoothness: 0.0             # x mean |mu(s) - mu(s')|^2 in the actor's loss (smooth actions)
# TD3's additions per member (docs/experiments/seed_sweeps.md: what helped): two critics and the smaller target value,
# N(0, target_noise) clipped to +-target_noise_clip on the target action, the actor stepping once
# per policy_delay critic steps. Off for the arm, which learns without them.
twin_critics: false
target_noise: 0.0
target_noise_clip: 0.5
policy_delay: 1
policy_average_rate: 0.0   # > 0: each member's policy is its actor averaged, average += this x (actor - average)
                           # after every actor step; the online actor explores and learns (0: the actor itself)
replay_capacity: 50000
subsample_ratio: 0.5     # m/n of the m-out-of-n bootstrap; 1 = plain DDPG replay
warmup_transitions: 1000
updates_per_step: 1      # updates of every member per environment step (Algorithm 1: 1)
n_step: 1                # rewards per stored transition: the critic's target bootstraps n steps on (Algorithm 1: 1)
noise_theta: 0.15        # Ornstein-Uhlenbeck, per action dimension, fresh each episode
noise_sigma: 0.3
noise_dt: 1.0
noise_decay: 0.99        # sigma x this after every episode ...
min_noise_scale: 0.1     # ... down to this fraction of its start value
eval_episodes: 100       # after training: Table 1 on these many episodes (0: skip)
eval_seed: 12345
check_every: 25          # episodes: then a validation (check_episodes episodes without noise, passed
                         # when every one reaches the goal) and a full checkpoint (run.ckpt, with the
                         # replay: resume:=true goes on from it); 0: one chunk, no validation
check_episodes: 20       # validation episodes (their own seeds, apart from the evaluation's)
keep_rule: latest        # which passed check is best_actors.ckpt: latest, fastest, most_members
keep_partial: false      # as train_torcs.yaml's: the validation here has one environment, so it
                         # changes nothing
minutes: 0.0             # wall-time budget over all resumes (0: none; episodes still bound it)
step_budget: 0           # environment steps over all resumes: training stops at the first check after them (0: none)
resume: false            # true: go on from output_dir's run.ckpt
accept_changed_settings: false  # resume: go on with settings other than the run's settings.yaml (else refused)
force: false             # true: start over in an output_dir that holds a run (else refused)
step_timeout: 5.0        # s to wait for an observation before giving up
publish_transitions: false
wait_for_recorder: false # true: start only once rosbag record subscribed (train_arm.launch record:=true)
env_dt: 0.1              # s of simulated time per step, for the episode summaries
