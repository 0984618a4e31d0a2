# The road racing configuration with brake pulses, over config/train_torcs.yaml and torcs_policy.yaml
# (bamddpg_torcs_experiment --settings config/racing_road_pulses.yaml; train_torcs.launch
# settings:=...): config/racing_road.yaml's reward and gearbox, trained on eight road tracks in
# turn for 1.8 M environment steps (32-35 minutes each, two runs at a time on a 2-core machine),
# exploring with brake pulses, learning from three-step returns, and keeping the lap check that
# laps the most training tracks until one laps them all. Aalborg, CG1 and CG2 are
# held out for testing. docs/racing.md ("Three-step returns with exploration that decays to 0.3
# on 10 seeds") has what it gives; before 2026-12-25 this file had one-step returns and the
# 0.1 noise floor (--n-step 1 --min-noise-scale 0.1 runs it as it was).
reward: progress                           # the speed along the track, uncapped
reward_center_penalty: 0.0
gear_upshift_kmh: [83, 131, 178, 227, 277] # car1-trb1 at 9000 rpm, near its power peak
gear_downshift_margin_kmh: 10              # shift down only 10 km/h below a gear's upshift speed
brake_pulse_probability: 0.02              # exploring: a full-brake pulse begins in 2 % of steps ...
brake_pulse_steps: 5                       # ... and lasts 5 steps
n_step: 3                                  # the critic's target: three rewards, then the critic's value
min_noise_scale: 0.3                       # exploration decays to 0.3 of its start, not 0.1: it keeps the
                                           # road tracks three-step returns alone lose
keep_rule: fastest                         # the lapping check with the fastest lap is best_actors.ckpt ...
keep_partial: true                         # ... and until one laps every track, the one lapping the most
track: [road/alpine-2, road/e-track-2, road/ole-road-1, road/street-1, road/forza, road/ruudskogen, road/corkscrew, road/e-track-1]
step_budget: 1800000                       # the steps bound the run, whatever the machine's load
minutes: 0.0
episodes: 100000
