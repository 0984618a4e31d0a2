cmake_minimum_required(VERSION 3.10)
project(bamddpg)

# catkin leaves the build type empty, which means no optimisation at all.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SimdFlags)
# -Wno-maybe-uninitialized: GCC 12 reports its own AVX-512 intrinsics (the `__Y = __Y` idiom).
add_compile_options(-Wall -Wextra -Wno-maybe-uninitialized ${BAMDDPG_SIMD_FLAGS})
# Eigen: our own thread pool parallelises across members, and the matrix-product blocking buffers
# (up to about 1 MB at these layer sizes) go on the stack instead of the heap, so an update
# allocates nothing.
add_compile_definitions(EIGEN_DONT_PARALLELIZE EIGEN_STACK_ALLOCATION_LIMIT=4194304)

find_package(catkin REQUIRED COMPONENTS
  roscpp tf2 tf2_ros sensor_msgs std_msgs std_srvs geometry_msgs nav_msgs rosgraph_msgs diagnostic_updater
  diagnostic_msgs visualization_msgs message_generation)
find_package(Eigen3 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)

add_message_files(FILES
  ActionSpread.msg
  ArmCommand.msg
  ArmObservation.msg
  CarCommand.msg
  CarState.msg
  CarStep.msg
  EpisodeSummary.msg
  Transition.msg
)
add_service_files(FILES ResetEpisode.srv RestartRace.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES bamddpg_util bamddpg_learning bamddpg_arm bamddpg_torcs bamddpg_run
  CATKIN_DEPENDS roscpp tf2 tf2_ros sensor_msgs std_msgs std_srvs geometry_msgs nav_msgs rosgraph_msgs diagnostic_updater
    diagnostic_msgs visualization_msgs message_runtime
  DEPENDS EIGEN3 urdfdom ZLIB
)

# ---------------------------------------------------------------------------------------------
# The ROS-free core, one library per folder of src/core (and include/bamddpg), each linked with
# --no-undefined so that a folder can only use the ones beneath it:
#   util  <-  learning  <-  envs/arm, envs/torcs  <-  run
add_library(bamddpg_util SHARED
  src/core/util/lockstep_threads.cpp
  src/core/util/parallel_for.cpp
  src/core/util/settings.cpp
  src/core/util/text_file.cpp
)
target_link_libraries(bamddpg_util PUBLIC Threads::Threads)
# The networks, the replay buffer and its bootstrap, the members, the ensemble, checkpoints and
# Algorithm 1's loop (against the Environment interface of envs/environment.h).
add_library(bamddpg_learning SHARED
  src/core/learning/adam.cpp
  src/core/learning/bootstrap.cpp
  src/core/learning/central_replay.cpp
  src/core/learning/checkpoint.cpp
  src/core/learning/ddpg_member.cpp
  src/core/learning/ensemble.cpp
  src/core/learning/evaluate.cpp
  src/core/learning/mlp.cpp
  src/core/learning/ou_noise.cpp
  src/core/learning/replay_buffer.cpp
  src/core/learning/return_window.cpp
  src/core/learning/train.cpp
  src/core/learning/training_profile.cpp
  src/core/learning/update_scheduler.cpp
)
target_link_libraries(bamddpg_learning PUBLIC bamddpg_util ZLIB::ZLIB)
# The 2-link arm of section 4.1 (its geometry from the URDF).
add_library(bamddpg_arm SHARED
  src/core/envs/arm/arm_geometry.cpp
  src/core/envs/arm/arm_task.cpp
)
target_link_libraries(bamddpg_arm PUBLIC bamddpg_learning PRIVATE ${urdfdom_LIBRARIES})
# TORCS: the SCR protocol and link, the races (launcher, zygote, rotation) and the task.
add_library(bamddpg_torcs SHARED
  src/core/envs/torcs/drive_watch.cpp
  src/core/envs/torcs/scr_client.cpp
  src/core/envs/torcs/scr_link.cpp
  src/core/envs/torcs/scr_protocol.cpp
  src/core/envs/torcs/torcs_environment.cpp
  src/core/envs/torcs/torcs_launch_spec.cpp
  src/core/envs/torcs/torcs_race.cpp
  src/core/envs/torcs/torcs_race_rotation.cpp
  src/core/envs/torcs/torcs_task.cpp
  src/core/envs/torcs/track_borders.cpp
)
target_link_libraries(bamddpg_torcs PUBLIC bamddpg_learning)
# A training run: its settings, its directory (lock, checkpoints, curves) and the experiments.
add_library(bamddpg_run SHARED
  src/core/run/arm_experiment.cpp
  src/core/run/checkpoint_policy.cpp
  src/core/run/run_lock.cpp
  src/core/run/run_settings.cpp
  src/core/run/run_spec.cpp
  src/core/run/torcs_experiment.cpp
  src/core/run/training_run.cpp
  src/core/run/training_session.cpp
)
target_link_libraries(bamddpg_run PUBLIC bamddpg_arm bamddpg_torcs)
set(BAMDDPG_CORE_LIBRARIES bamddpg_util bamddpg_learning bamddpg_arm bamddpg_torcs bamddpg_run)
foreach(library ${BAMDDPG_CORE_LIBRARIES})
  target_include_directories(${library} PUBLIC include)
  # SYSTEM: Eigen's own warnings are not ours to fix.
  target_include_directories(${library} SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR} ${urdfdom_INCLUDE_DIRS})
  set_target_properties(${library} PROPERTIES LINK_FLAGS "-Wl,--no-undefined")
endforeach()
# The whole core, for the nodes, tools and tests.
add_library(bamddpg_core INTERFACE)
target_link_libraries(bamddpg_core INTERFACE bamddpg_run)

install(TARGETS ${BAMDDPG_CORE_LIBRARIES}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/bamddpg/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

# ---------------------------------------------------------------------------------------------
# ROS nodes: thin wrappers around the core.
add_library(bamddpg_nodes
  src/nodes/arm_trainer_setup.cpp
  src/nodes/arm_sim.cpp
  src/nodes/bridge_track_angles.cpp
  src/nodes/car_state_conversions.cpp
  src/nodes/car_views.cpp
  src/nodes/hosted_bridges.cpp
  src/nodes/inference.cpp
  src/nodes/policy_loader.cpp
  src/nodes/ros_arm_environment.cpp
  src/nodes/ros_torcs_environment.cpp
  src/nodes/torcs_bridge.cpp
  src/nodes/torcs_inference.cpp
  src/nodes/torcs_trainer_setup.cpp
  src/nodes/trainer.cpp
)
target_include_directories(bamddpg_nodes PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(bamddpg_nodes PUBLIC bamddpg_core ${catkin_LIBRARIES})
add_dependencies(bamddpg_nodes ${PROJECT_NAME}_generate_messages_cpp)
install(TARGETS bamddpg_nodes LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})

foreach(node arm_sim trainer inference evaluator torcs_bridge torcs_inference)
  add_executable(${node}_node src/nodes/${node}_main.cpp)
  target_link_libraries(${node}_node bamddpg_nodes)
  install(TARGETS ${node}_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()
# The TORCS loop benchmark through ROS (launch/bench_torcs.launch).
add_executable(torcs_loop_bench src/nodes/torcs_loop_bench_main.cpp)
target_link_libraries(torcs_loop_bench bamddpg_nodes)
install(TARGETS torcs_loop_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---------------------------------------------------------------------------------------------
# ROS-free command-line tools (rosrun bamddpg <tool>). The training tools read config/*.yaml.
add_library(bamddpg_tool_settings STATIC src/tools/yaml_settings.cpp)
target_link_libraries(bamddpg_tool_settings bamddpg_core yaml-cpp)
target_compile_definitions(bamddpg_tool_settings PRIVATE
  BAMDDPG_SOURCE_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config")
add_executable(bamddpg_arm_experiment src/tools/arm_experiment_main.cpp)
target_link_libraries(bamddpg_arm_experiment bamddpg_core bamddpg_tool_settings)

add_executable(bamddpg_bench src/tools/bench_main.cpp)
target_link_libraries(bamddpg_bench bamddpg_core)

install(TARGETS bamddpg_arm_experiment bamddpg_bench RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY urdf config launch rviz policies DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

add_executable(bamddpg_scr_drive src/tools/scr_drive_main.cpp)
target_link_libraries(bamddpg_scr_drive bamddpg_core)
add_executable(bamddpg_torcs_experiment src/tools/torcs_experiment_main.cpp)
target_link_libraries(bamddpg_torcs_experiment bamddpg_core bamddpg_tool_settings)
add_executable(bamddpg_merge_actors src/tools/merge_actors_main.cpp)
target_link_libraries(bamddpg_merge_actors bamddpg_core bamddpg_tool_settings)
install(TARGETS bamddpg_scr_drive bamddpg_torcs_experiment bamddpg_merge_actors RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---------------------------------------------------------------------------------------------
# The TORCS robot module (SCR protocol server), built against the headers of Debian's TORCS
# source package, which scripts/fetch_torcs_headers.sh puts in a cache (no binary package has
# them). Without them the module is skipped, and so is its test.
set(BAMDDPG_TORCS_HEADERS "" CACHE PATH "TORCS robot-module headers (scripts/fetch_torcs_headers.sh)")
set(BAMDDPG_TORCS_LIBDIR "/usr/lib/x86_64-linux-gnu/torcs/lib" CACHE PATH "TORCS's own libraries")
set(BAMDDPG_TORCS_DRIVER_DIR "${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME}/torcs_driver")
if(BAMDDPG_TORCS_HEADERS AND EXISTS "${BAMDDPG_TORCS_HEADERS}/robot.h" AND EXISTS "${BAMDDPG_TORCS_LIBDIR}/librobottools.so")
  add_library(bamddpg_scr MODULE
    src/torcs_robot/bamddpg_scr.cpp
    src/torcs_robot/race_zygote.cpp
    src/torcs_robot/scr_sensors.cpp
    src/torcs_robot/scr_server.cpp
    src/torcs_robot/track_sampling.cpp
    src/core/envs/torcs/scr_protocol.cpp
    src/core/envs/torcs/track_borders.cpp
    src/core/util/text_file.cpp
  )
  target_include_directories(bamddpg_scr PRIVATE include)
  target_include_directories(bamddpg_scr SYSTEM PRIVATE ${BAMDDPG_TORCS_HEADERS})
  target_link_libraries(bamddpg_scr PRIVATE "${BAMDDPG_TORCS_LIBDIR}/librobottools.so" "${BAMDDPG_TORCS_LIBDIR}/libtgf.so")
  # TORCS loads drivers/<name>/<name>.so and calls the function <name>: no "lib" prefix.
  set_target_properties(bamddpg_scr PROPERTIES PREFIX "" OUTPUT_NAME bamddpg_scr
    LIBRARY_OUTPUT_DIRECTORY "${BAMDDPG_TORCS_DRIVER_DIR}" LINK_FLAGS "-Wl,--no-undefined")
  # Beside the nodes, where torcs_bridge_node looks for it (lib/bamddpg/torcs_driver).
  install(TARGETS bamddpg_scr LIBRARY DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}/torcs_driver)
  set(BAMDDPG_HAVE_TORCS_ROBOT TRUE)
  message(STATUS "bamddpg: building the TORCS robot module into ${BAMDDPG_TORCS_DRIVER_DIR}")
else()
  message(STATUS "bamddpg: TORCS robot headers not found (BAMDDPG_TORCS_HEADERS): robot module skipped")
endif()
# rosrun bamddpg torcs_race.sh; the launch files find it at $(find bamddpg)/scripts/ in both spaces.
install(PROGRAMS scripts/torcs_race.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/torcs_race.sh DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/scripts)

# ---------------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  set(BAMDDPG_CORE_TESTS
    test_mlp
    test_adam
    test_replay
    test_return_window
    test_bootstrap
    test_ou_noise
    test_ensemble
    test_parallel_for
    test_lockstep_threads
    test_update_scheduler
    test_text_file
    test_checkpoint
    test_arm_task
    test_train
    test_train_order
    test_ddpg_equations
    test_td3
    test_policy_average
    test_training_run
    test_arm_learning
    test_scr_protocol
    test_scr_client
    test_scr_link
    test_torcs_task
    test_drive_watch
    test_torcs_race_rotation
    test_track_borders
  )
  foreach(name ${BAMDDPG_CORE_TESTS})
    catkin_add_gtest(${name} test/core/${name}.cpp)
    target_link_libraries(${name} bamddpg_core bamddpg_tool_settings gtest_main)
    target_compile_definitions(${name} PRIVATE BAMDDPG_TEST_ARM_URDF="${CMAKE_CURRENT_SOURCE_DIR}/urdf/arm2d.urdf")
  endforeach()
  # The robot module's settings: its one TORCS-free source, tested without TORCS.
  catkin_add_gtest(test_scr_server_config test/core/test_scr_server_config.cpp src/torcs_robot/scr_server.cpp)
  target_link_libraries(test_scr_server_config bamddpg_core gtest_main)
  target_include_directories(test_scr_server_config PRIVATE src/torcs_robot)
  # Settings both ways: the shipped YAML, a run's settings.yaml, the tools' flags.
  catkin_add_gtest(test_checkpoint_policy test/core/test_checkpoint_policy.cpp)
  target_link_libraries(test_checkpoint_policy bamddpg_core bamddpg_tool_settings gtest_main)
  target_compile_definitions(test_checkpoint_policy PRIVATE BAMDDPG_MERGE_TOOL="$<TARGET_FILE:bamddpg_merge_actors>")
  add_dependencies(test_checkpoint_policy bamddpg_merge_actors)
  catkin_add_gtest(test_run_settings test/core/test_run_settings.cpp)
  target_link_libraries(test_run_settings bamddpg_core bamddpg_tool_settings gtest_main)
  target_compile_definitions(test_run_settings PRIVATE BAMDDPG_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config")
  # The arm tool killed and resumed 20 times ends with the uninterrupted run's actors.
  catkin_add_gtest(test_training_kills test/core/test_training_kills.cpp)
  target_link_libraries(test_training_kills bamddpg_core gtest_main)
  target_compile_definitions(test_training_kills PRIVATE BAMDDPG_TEST_ARM_URDF="${CMAKE_CURRENT_SOURCE_DIR}/urdf/arm2d.urdf"
                             BAMDDPG_ARM_TOOL="$<TARGET_FILE:bamddpg_arm_experiment>")
  add_dependencies(test_training_kills bamddpg_arm_experiment)
  # The learning-curve plots (Debian's python3-matplotlib).
  catkin_add_gtest(test_plot_runs test/core/test_plot_runs.cpp)
  target_link_libraries(test_plot_runs bamddpg_core gtest_main)
  target_compile_definitions(test_plot_runs PRIVATE BAMDDPG_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/scripts/plot_runs.py")

  # Without the robot module its tests are not built: scripts/test.sh reports them by name, as
  # skipped, or as failed where TORCS is required (CI), so none disappears quietly.
  set(BAMDDPG_TORCS_TESTS test_torcs_robot test_torcs_learning test_torcs_bridge_real test_torcs_training_real
      test_torcs_kills_over_ros test_torcs_launcher_kills test_torcs_restart_stress)
  if(BAMDDPG_HAVE_TORCS_ROBOT)
    file(REMOVE "${PROJECT_BINARY_DIR}/tests_not_built.txt")
  else()
    string(REPLACE ";" "\n" not_built "${BAMDDPG_TORCS_TESTS}")
    file(WRITE "${PROJECT_BINARY_DIR}/tests_not_built.txt" "${not_built}\n")
  endif()
  if(BAMDDPG_HAVE_TORCS_ROBOT)
    # Against the real simulator: scripts/torcs_race.sh starts TORCS with our robot module.
    catkin_add_gtest(test_torcs_robot test/torcs/test_torcs_robot.cpp)
    target_link_libraries(test_torcs_robot bamddpg_core bamddpg_tool_settings gtest_main)
    target_compile_definitions(test_torcs_robot PRIVATE
      BAMDDPG_TORCS_RACE="${CMAKE_CURRENT_SOURCE_DIR}/scripts/torcs_race.sh"
      BAMDDPG_TORCS_DRIVER_DIR="${BAMDDPG_TORCS_DRIVER_DIR}"
      BAMDDPG_SHIPPED_POLICY="${CMAKE_CURRENT_SOURCE_DIR}/policies/aalborg_actors.ckpt"
      BAMDDPG_RACING_POLICY="${CMAKE_CURRENT_SOURCE_DIR}/policies/racing_actors.ckpt"
      BAMDDPG_ROAD_POLICY="${CMAKE_CURRENT_SOURCE_DIR}/policies/road_actors.ckpt"
      BAMDDPG_SCR_DRIVE="$<TARGET_FILE:bamddpg_scr_drive>")
    add_dependencies(test_torcs_robot bamddpg_scr bamddpg_scr_drive)
    # A short training with the default settings whose aggregate must lap Aalborg (deterministic).
    # Deterministic for one instruction set: another sums the products' terms in another order and
    # so learns another run. Seed 4's first lap-completing check (bamddpg_torcs_experiment --seed 4
    # --check-every 9 --stop-on-lap) comes after 81 rounds with AVX-512, after 72 with AVX2 and
    # after 72 with the x86-64 baseline (BAMDDPG_SIMD=portable: another run, which laps at the
    # same check by chance). Another instruction set gets 0: the test skips, saying so.
    if(BAMDDPG_SIMD_CHOSEN STREQUAL "avx512")
      set(_learning_rounds 81)
    elseif(BAMDDPG_SIMD_CHOSEN STREQUAL "avx2" OR BAMDDPG_SIMD_CHOSEN STREQUAL "portable")
      set(_learning_rounds 72)
    else()
      set(_learning_rounds 0)
    endif()
    catkin_add_gtest(test_torcs_learning test/torcs/test_torcs_learning.cpp)
    target_link_libraries(test_torcs_learning bamddpg_core bamddpg_tool_settings gtest_main)
    target_compile_definitions(test_torcs_learning PRIVATE
      BAMDDPG_TORCS_RACE="${CMAKE_CURRENT_SOURCE_DIR}/scripts/torcs_race.sh"
      BAMDDPG_TORCS_DRIVER_DIR="${BAMDDPG_TORCS_DRIVER_DIR}"
      BAMDDPG_LEARNING_TEST_SEED=4 BAMDDPG_LEARNING_TEST_EPISODES=${_learning_rounds} BAMDDPG_LEARNING_TEST_ENVS=3
      BAMDDPG_LEARNING_TEST_SIMD="${BAMDDPG_SIMD_CHOSEN}")
    add_dependencies(test_torcs_learning bamddpg_scr)
    # The launcher SIGKILLed 200 times, a TorcsRace's owner 100 times: nothing of a race outlives them.
    catkin_add_gtest(test_torcs_launcher_kills test/torcs/test_torcs_launcher_kills.cpp)
    target_link_libraries(test_torcs_launcher_kills bamddpg_core gtest_main)
    target_compile_definitions(test_torcs_launcher_kills PRIVATE
      BAMDDPG_TORCS_RACE="${CMAKE_CURRENT_SOURCE_DIR}/scripts/torcs_race.sh"
      BAMDDPG_TORCS_DRIVER_DIR="${BAMDDPG_TORCS_DRIVER_DIR}")
    add_dependencies(test_torcs_launcher_kills bamddpg_scr)
  endif()

  # The car's odometry, tf and scans (no master needed).
  catkin_add_gtest(test_car_views test/ros/test_car_views.cpp)
  target_link_libraries(test_car_views bamddpg_nodes gtest_main)
  find_package(rostest REQUIRED)
  find_package(rosbag REQUIRED)
  foreach(name arm_sim node_params inference train_e2e torcs_bridge ros_torcs_environment)
    add_rostest_gtest(test_${name} test/ros/${name}.test test/ros/test_${name}.cpp)
    target_link_libraries(test_${name} bamddpg_nodes bamddpg_tool_settings ${rosbag_LIBRARIES})
    target_include_directories(test_${name} PRIVATE ${rosbag_INCLUDE_DIRS})
    target_compile_definitions(test_${name} PRIVATE BAMDDPG_NODE_DIR="${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME}"
                               BAMDDPG_LAUNCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}/launch")
    add_dependencies(test_${name} arm_sim_node trainer_node inference_node evaluator_node torcs_bridge_node
                     torcs_inference_node)
  endforeach()
  if(BAMDDPG_HAVE_TORCS_ROBOT)
    add_rostest_gtest(test_torcs_bridge_real test/torcs/torcs_bridge_real.test test/torcs/test_torcs_bridge_real.cpp)
    target_link_libraries(test_torcs_bridge_real bamddpg_nodes)
    target_include_directories(test_torcs_bridge_real PRIVATE src/nodes)
    add_dependencies(test_torcs_bridge_real torcs_bridge_node bamddpg_scr)
    add_rostest_gtest(test_torcs_training_real test/torcs/torcs_training_real.test
                      test/torcs/test_torcs_training_real.cpp)
    target_link_libraries(test_torcs_training_real bamddpg_nodes bamddpg_tool_settings)
    target_compile_definitions(test_torcs_training_real PRIVATE
      BAMDDPG_TORCS_RACE="${CMAKE_CURRENT_SOURCE_DIR}/scripts/torcs_race.sh"
      BAMDDPG_TORCS_DRIVER_DIR="${BAMDDPG_TORCS_DRIVER_DIR}")
    add_dependencies(test_torcs_training_real torcs_bridge_node trainer_node bamddpg_scr)
    add_rostest(test/torcs/torcs_training_real_tracks.test DEPENDENCIES test_torcs_training_real)
    add_rostest_gtest(test_torcs_kills_over_ros test/torcs/torcs_kills_over_ros.test
                      test/torcs/test_torcs_kills_over_ros.cpp)
    target_link_libraries(test_torcs_kills_over_ros bamddpg_nodes)
    add_dependencies(test_torcs_kills_over_ros torcs_bridge_node trainer_node bamddpg_scr)
    add_rostest_gtest(test_torcs_restart_stress test/torcs/torcs_restart_stress.test
                      test/torcs/test_torcs_restart_stress.cpp)
    target_link_libraries(test_torcs_restart_stress bamddpg_nodes)
    target_include_directories(test_torcs_restart_stress PRIVATE src/nodes)
    add_dependencies(test_torcs_restart_stress torcs_bridge_node bamddpg_scr)
  endif()
endif()
