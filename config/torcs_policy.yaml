# How a TORCS policy acts: shared by training, evaluation and driving (a checkpoint holds the
# networks, not the control period they were trained with).
action_repeat: 4   # packets (0.02 s each) one action is held for: a 0.08 s control period
