# The car's states since its last command, oldest first: the packets a held command drove
# (CarCommand.hold) and then the one whose command is awaited now. A driver that holds its action
# reads one of these per action instead of one CarState per packet; car_state still carries every
# packet alone. The last step of a race that ended under a held command is published as far as it
# got, before the next race's first.
std_msgs/Header header   # the last state's
CarState[] states
