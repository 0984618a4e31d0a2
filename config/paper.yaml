# The paper's configuration, over config/train_torcs.yaml and torcs_policy.yaml
# (bamddpg_torcs_experiment --paper; train_torcs.launch settings:=$(find bamddpg)/config/paper.yaml):
# plain DDPG members and the paper's task, none of this package's additions. What the paper does
# not state (noise, action repeat, reward scale, network sizes) stays the package's.
actor_preactivation_penalty: 0.0
actor_smoothness: 0.0
twin_critics: false        # no TD3: one critic, no target smoothing, an actor step per critic step
target_noise: 0.0
policy_delay: 1
policy_average_rate: 0.0  # the policy is the actor itself, as in the paper
n_step: 1                  # one-step targets, as eq. 4
brake_mapping: affine      # Table 3's brake from the actor's [-1, 1]
pedals: both
observe_previous_action: false
brake_keep_probability: 1.0
brake_pulse_probability: 0.0
reward: eq14
reward_center_penalty: 0.0
gear_upshift_kmh: [50, 80, 110, 140, 170]
gear_downshift_margin_kmh: 0.0
no_progress_steps: 5000    # = max_steps: only leaving the track, running backwards and the step limit end an episode
envs: 1                    # one race, the members taking turns (Algorithm 1 with one environment)
keep_rule: latest
keep_partial: false
