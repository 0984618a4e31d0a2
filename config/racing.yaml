# The racing configuration, over config/train_torcs.yaml and torcs_policy.yaml
# (bamddpg_torcs_experiment --settings config/racing.yaml; train_torcs.launch settings:=...).
# docs/racing.md has what each change did to lap times against TORCS's own robots.
reward: progress                           # the speed along the track, uncapped (eq. 14 caps turns at 90.5 km/h)
reward_center_penalty: 0.0
gear_upshift_kmh: [83, 131, 178, 227, 277] # car1-trb1 at 9000 rpm, near its power peak
keep_rule: fastest                         # the lapping check with the fastest lap is best_actors.ckpt
