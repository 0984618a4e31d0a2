# A driving command answering the CarState with the same race and step (torcs_bridge_node sends
# nothing else for that packet). Gears are automatic.
std_msgs/Header header
uint32 race
uint32 step
float64 steer      # [-1, 1], +1 full left (0.366 rad of wheel angle at full lock)
float64 throttle   # [0, 1]
float64 brake      # [0, 1]
uint32 hold        # the bridge also answers the race's next `hold` packets with this command, at
                   # once (a driver repeating its action: 3 for TORCS training's 4 ticks a step)
