// torcs_loop_bench: times the TORCS loop through ROS (launch/bench_torcs.launch). It counts the
// bridge's car_state packets for ~seconds, optionally answering each with a constant command
// (~answer: true; otherwise another node drives or learns), and prints key: value lines: packets
// per second and the bridge's packet-to-command latency p50 / p99 from its diagnostics.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>

#include "bamddpg/CarCommand.h"
#include "bamddpg/CarState.h"
#include "param_reader.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "torcs_loop_bench");
  return bamddpg::nodes::runNode("torcs_loop_bench", [](ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
    const bamddpg::nodes::ParamReader params(private_nh);
    const double seconds = params.positive("seconds");
    const double warmup = params.get<double>(
        "warmup", [](const double& v) { return v >= 0.0; }, ">= 0");
    const bool answer = params.get<bool>("answer");
    std::atomic<long> packets{0};
    std::mutex mutex;
    std::map<std::string, std::string> diagnostics;
    ros::Publisher command_pub = nh.advertise<bamddpg::CarCommand>("car_command", 10);
    uint32_t last_race = 0, last_step = 0;  // one subscription's callbacks never overlap in roscpp
    ros::Subscriber state_sub = nh.subscribe<bamddpg::CarState>(
        "car_state", 10,
        [&](const bamddpg::CarState::ConstPtr& state) {
          // The bridge publishes a state again while its command is missing: count packets once.
          if (packets > 0 && state->race == last_race && state->step == last_step) return;
          last_race = state->race;
          last_step = state->step;
          ++packets;
          if (!answer) return;
          bamddpg::CarCommand command;
          command.race = state->race;
          command.step = state->step;
          command.throttle = 0.3;
          command_pub.publish(command);
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& array) {
          std::lock_guard<std::mutex> lock(mutex);
          for (const auto& status : array->status) {
            if (status.name.find("SCR link") == std::string::npos) continue;
            for (const auto& kv : status.values) diagnostics[kv.key] = kv.value;
          }
        });
    ros::AsyncSpinner spinner(2);
    spinner.start();
    while (ros::ok() && packets == 0) ros::WallDuration(0.01).sleep();
    ros::WallDuration(warmup).sleep();
    const long start_packets = packets;
    const ros::WallTime start = ros::WallTime::now();
    ros::WallDuration(seconds).sleep();
    const double elapsed = (ros::WallTime::now() - start).toSec();
    const long counted = packets - start_packets;
    ros::WallDuration(1.2).sleep();  // one more diagnostics period, so the window covers the run
    std::lock_guard<std::mutex> lock(mutex);
    std::printf("packets_per_s: %.0f\n", counted / elapsed);
    std::printf("packet_to_command_us_p50: %s\n", diagnostics["packet to command p50 (us)"].c_str());
    std::printf("packet_to_command_us_p99: %s\n", diagnostics["packet to command p99 (us)"].c_str());
    std::printf("late_commands: %s\n", diagnostics["late commands"].c_str());
    std::fflush(stdout);
    ros::shutdown();
    return 0;
  });
}
