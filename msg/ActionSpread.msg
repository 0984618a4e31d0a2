# How much the ensemble's members agree on an action.
std_msgs/Header header
float32[] mean      # the aggregated action (the published command)
float32[] std       # population standard deviation per action dimension
float32[] members   # every member's action, member-major: members[i * len(mean) + d]
