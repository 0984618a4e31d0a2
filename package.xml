<?xml version="1.0"?>
<package format="3">
  <name>bamddpg</name>
  <version>0.2.0</version>
  <description>
    Bootstrapped aggregated multi-DDPG (BAMDDPG): an ensemble of DDPG actor-critic pairs sharing
    one replay buffer, each learning from its own m-out-of-n bootstrap subsample, whose mean action
    is the final policy. Benchmarks: a URDF-described 2-link planar arm and the TORCS racing
    simulator over the SCR UDP protocol.
  </description>
  <maintainer email="maintainers@bamddpg.dev">bamddpg maintainers</maintainer>
  <!-- The TORCS robot module links against TORCS (GPL-2+), so the package is GPL too. -->
  <license>GPL-2.0-or-later</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>eigen</depend>
  <depend>urdfdom</depend>
  <depend>zlib</depend>
  <depend>yaml-cpp</depend>
  <!-- The robot module builds against TORCS's libraries (and plib, which its headers include)
       and every TORCS test and drive runs torcs-bin. -->
  <depend>torcs</depend>
  <build_depend>plib</build_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>diagnostic_aggregator</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
</package>
