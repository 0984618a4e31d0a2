# arm_sim_node: the 2D arm task (shared/spec/arm2d.md). Geometry comes from robot_description.
dt: 0.1               # s per step; a joint turns by action * dt rad
goal_radius: 15.0     # px (100 px = 1 m): "on goal" below this finger distance
hold_steps: 50        # success once the finger stayed on goal for more than this many steps
max_steps: 200        # episode time limit (steps)
real_time: false      # false: lockstep, one step per command (training); true: steps at 1/dt Hz
publish_link_tf: true # false when robot_state_publisher publishes the links from joint_states
frame_prefix: ""      # before every frame name; arm_env.launch sets its namespace (env0/, ...)
publish_clock: true   # with /use_sim_time: publish /clock, advanced by dt per step (one env only)
first_seed: 0         # seed of the episode that starts with the node
