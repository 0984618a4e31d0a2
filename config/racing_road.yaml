# The six-track road racing configuration, over config/train_torcs.yaml and torcs_policy.yaml
# (bamddpg_torcs_experiment --settings config/racing_road.yaml; train_torcs.launch settings:=...):
# config/racing.yaml's reward and gearbox with a downshift margin, trained on six road tracks in
# turn for 2.2 M environment steps. Aalborg, CG1 and CG2 are held out for testing. The shipped
# road policy trains with config/racing_road_pulses.yaml, which goes further.
# docs/racing.md ("The road racing configuration") has what it gives over 10 seeds.
reward: progress                           # the speed along the track, uncapped
reward_center_penalty: 0.0
gear_upshift_kmh: [83, 131, 178, 227, 277] # car1-trb1 at 9000 rpm, near its power peak
gear_downshift_margin_kmh: 10              # shift down only 10 km/h below a gear's upshift speed
keep_rule: fastest                         # the lapping check with the fastest lap is best_actors.ckpt
track: [road/alpine-2, road/e-track-2, road/ole-road-1, road/street-1, road/forza, road/ruudskogen]
step_budget: 2200000                       # 36-39 minutes each, two runs at a time on a 2-core machine
minutes: 0.0                               # the steps bound the run, whatever the machine's load
episodes: 100000
