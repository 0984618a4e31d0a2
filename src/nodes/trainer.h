// trainer_node: the ensemble and the replay buffer, trained over ROS on one or more environments
// served by other nodes (namespaces env0, env1, ...: arm_sim_node for the arm, torcs_bridge_node
// for TORCS), with Algorithm 1's two modes: one environment, members take turns; several, member
// k bound to env k.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <chrono>

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "bamddpg/learning/train.h"
#include "bamddpg/run/training_session.h"
#include "param_reader.h"
#include "ros_environment.h"

namespace bamddpg {
namespace nodes {

// What a task hands the trainer: its run's settings (read once, written once into settings.yaml),
// its environments, and its evaluation.
struct TrainerSetup {
  // What else the trainer's process hosts for the environments (bridges_in_trainer), first so
  // that it goes last: after every environment that talks to it.
  std::shared_ptr<void> hosted;
  Learner learner;
  RunPlan plan;
  SettingsList settings;  // the run specification's lines (run_spec.h)
  std::vector<std::unique_ptr<RosEnvironment>> environments;
  // After training: evaluates, writes its tables into the output directory and returns the
  // Markdown to print. Empty: no evaluation.
  std::function<std::string(Ensemble&, const std::string& output_dir)> evaluate;
  // Between chunks of training: judges the ensemble (TORCS: a lap of the training track; the arm:
  // a few episodes), so the best one is kept. Empty: no validation. `members` asks for every
  // subpolicy to be judged too (the most_members keep rule).
  std::function<Validation(Ensemble&, bool members, int failures_allowed)> validate;
  std::string checks_file = "checks.csv";
};

// The environments' common settings, read by the trainer for every task.
struct EnvironmentParams {
  double step_timeout_s = 5.0;
  bool publish_transitions = false;
};

// The task-specific parts (arm_trainer_setup.cpp, torcs_trainer_setup.cpp).
TrainerSetup armTrainerSetup(const ParamReader& params, ros::NodeHandle& nh, const EnvironmentParams& envs);
TrainerSetup torcsTrainerSetup(const ParamReader& params, ros::NodeHandle& nh, const EnvironmentParams& envs);

class TrainerNode {
 public:
  // Throws ParamError naming a missing or invalid parameter.
  TrainerNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  // Trains, saves, evaluates; returns the process exit code.
  int run();

 private:
  void onEpisode(const EpisodeRecord& record);
  void onCheck(const CheckRecord& check);
  // Episodes and updates per second, replay size, time since the last checkpoint.
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  // The evaluation of the best validation's actors (when there is one) and of the last ones.
  void evaluate();
  bool onSave(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response);
  void serveSaveRequest();
  void save(const std::string& why);
  void waitForRecorder();

  // The run directory and how this process takes it up (parameters output_dir, resume, force,
  // accept_changed_settings).
  RunPlace runPlace(const ParamReader& params) const;
  Validator validator() const;

  TrainerSetup setup_;
  std::string output_dir_;
  std::unique_ptr<TrainingSession> session_;

  ros::Publisher episode_pub_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diagnostics_timer_;
  // Written by the training thread, read by the diagnostics timer.
  std::atomic<long> episodes_done_{0}, updates_done_{0}, replay_size_{0};
  long last_episodes_ = 0, last_updates_ = 0;  // at the previous report
  std::chrono::steady_clock::time_point last_report_ = std::chrono::steady_clock::now();
  ros::ServiceServer save_srv_;
  bool wait_for_recorder_ = false;

  // The save service asks; the training thread saves between two steps.
  std::mutex save_mutex_;
  std::condition_variable saved_;
  bool save_requested_ = false;
  bool save_done_ = false;
  bool training_ = false;
  std::string save_message_;
};

}  // namespace nodes
}  // namespace bamddpg
