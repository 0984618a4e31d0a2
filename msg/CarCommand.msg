# A driving command answering the CarState with the same race and step (torcs_bridge_node sends
# nothing else for that packet). Gears are automatic, shifting up at upshift_kmh.
std_msgs/Header header
uint32 race
uint32 step
float64 steer      # [-1, 1], +1 full left (0.366 rad of wheel angle at full lock)
float64 throttle   # [0, 1]
float64 brake      # [0, 1]
float64[] upshift_kmh  # the automatic gearbox's 5 upshift speeds, ascending (km/h); empty: the
                       # standard 50/80/110/140/170 (the policy's gear_upshift_kmh setting)
float64 downshift_margin_kmh  # >= 0: a gear is left downwards only below its upshift speed less this
                              # (the policy's gear_downshift_margin_kmh; 0: no hysteresis)
uint32 hold        # the bridge also answers the race's next `hold` packets with this command, at
                   # once (a driver repeating its action: 3 for TORCS training's 4 ticks a step)
