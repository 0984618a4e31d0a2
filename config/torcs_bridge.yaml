# torcs_bridge_node: one car over the SCR protocol (shared/spec/scr-protocol.md).
server_address: 127.0.0.1   # numeric IPv4 of the SCR server (TORCS with our bamddpg_scr robot or any other)
port: 3001                  # 3001 + car index
client_id: SCR              # the id sent to a server the bridge does not start (launch_races: a random one)
# track_angles, the directions of the 19 track-edge sensors (degrees), are the policy's:
# config/torcs_policy.yaml, which torcs_env.launch loads here too (with the settings file).
policy_checkpoint: ""       # an actors file: ask for the track_angles of the policy it stores instead
                            # (drive_torcs.launch and eval_torcs.launch give their checkpoint); empty: track_angles
identify_resend: 0.05       # s between identification attempts (a new race listens within ~0.1 s)
identify_timeout: 60.0      # s before a missing server is reported (the bridge keeps trying)
sync: true                  # true: wait for the command of every packet (training); false: answer window
answer_window: 0.01         # s after a packet within which its command is sent (sync: false)
command_timeout: 20.0       # s (sync: true) before the car goes on with the last command
min_packet_rate: 1.0        # Hz: car_state slower than this over 5 s is a warning in /diagnostics
publish_clock: false        # /clock from the simulated time, for /use_sim_time: at each packet whose
                            # command is awaited (each step of a held command) and while the race waits
clock_rate_limit: 100.0     # Hz of wall time at most for those (0: no limit): every node reads /clock
# The car in tf (REP 105): odom -> base_link from the pose extension, and nav_msgs/Odometry on
# odom; the launch files prefix both with the environment's namespace (env0/odom, ...).
odom_frame: odom
base_frame: base_link
publish_odometry: true      # odom and the transform (only from servers that send the pose extension)
publish_scans: true         # track_scan and focus_scan: the rays as sensor_msgs/LaserScan in base_frame
publish_track: true         # launch_races: track_markers, the track and the car for rviz (latched, once per track)
# The bridge can start the races itself: a headless race at a time, a new one when it ends.
launch_races: true
race_script: ""             # set by the launch files: $(find bamddpg)/scripts/torcs_race.sh
driver_dir: ""              # directory of bamddpg_scr.so; empty: the one built beside this node
track: road/aalborg
laps: 1
spare_port: 0               # launch_races: the next race loads on this port meanwhile (0: none; the launch files set port + 100)
