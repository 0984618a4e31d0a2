# torcs_inference_node (drive_torcs.launch), over config/torcs_policy.yaml: when a drive ends.
# The bridge starts a new race whenever one ends, and a car stuck off the track races on as long
# as TORCS lets it, many times faster than real time: without an end, a recorded drive fills the disk.
races: 1              # races to drive, then the node exits (code 0), ending the launch (0: all)
give_up_after: 30.0   # s of simulated time in which the car gets less than 2 m further along the
                      # track (stuck, circling or backwards): the node says where and exits with
                      # code 1, ending the launch (0: never)
wait_for_recorder: false  # true: answer the first packet only once a recorder subscribed to car_command
                          # (drive_torcs.launch record:=true), so the bag holds the race from its start
