# One observation of the 2D arm (paper section 4.1), in the reference task's units.
std_msgs/Header header
# [on_goal, (x1-gx)/200, (y1-gy)/200, (x2-gx)/200, (y2-gy)/200, (200-gx)/200, (200-gy)/200]:
# elbow (x1, y1), finger (x2, y2), goal (gx, gy) in pixels (100 px = 1 m), base at (200, 200).
float32[] state
float32 reward      # eq. 11 for the step that led here; 0 after a reset
bool done           # the episode is over (terminal or time limit)
bool terminal       # a true end: the goal was held for more than hold_steps steps
bool success
uint32 episode      # counts resets since the simulator started
uint32 step         # steps since the reset; a command answering this observation carries it
