# torcs_inference_node (drive_torcs.launch), over config/torcs_policy.yaml: what a drive does when
# the policy fails. A car stuck off the track goes on racing as long as TORCS lets it, and a race
# runs many times faster than real time: without an end, a recorded drive fills the disk.
give_up_after: 30.0   # s of simulated time in which the car gets less than 2 m further along the
                      # track (stuck, circling or backwards): the node says where and exits with
                      # code 1, ending the launch (0: never)
