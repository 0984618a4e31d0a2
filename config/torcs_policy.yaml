# How a TORCS policy acts: shared by training, evaluation and driving. Every actors file a run
# writes stores these seven, and drives with its own; these are for older files (and training).
action_repeat: 4   # packets (0.02 s each) one action is held for: a 0.08 s control period
brake_mapping: positive_part  # the actor's brake b in [-1, 1] -> pedal max(b, 0); affine: (b + 1) / 2
pedals: both       # both pedals pressed as mapped; one_foot: the larger pressed, the other released
observe_previous_action: false  # true: the observation ends with the action held the step before (32 values)
# Directions of the 19 track-edge sensors the policy observes (SCR's init), degrees, ascending in
# [-90, 90], the middle one 0; the bridges ask for them (a policy reads sensor k along angle k).
track_angles: [-90, -75, -60, -45, -30, -20, -15, -10, -5, 0, 5, 10, 15, 20, 30, 45, 60, 75, 90]
# The automatic gearbox: gear k + 1 above the k-th speed (km/h). These are the usual SCR client's;
# [83, 131, 178, 227, 277] shifts car1-trb1 at 9000 rpm, near its power peak (config/racing.yaml).
gear_upshift_kmh: [50, 80, 110, 140, 170]
# Hysteresis: a gear is left downwards only below its upshift speed less this (km/h). At 0 a car at
# a threshold shifts up, loses speed in the 0.15 s shift and shifts down again, for as long as it
# stays there (docs/racing.md).
gear_downshift_margin_kmh: 0.0
