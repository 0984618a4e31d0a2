#include "trainer.h"

#include <sys/stat.h>

#include <cstdio>

#include "arm_learning_params.h"
#include "bamddpg/EpisodeSummary.h"
#include "bamddpg/checkpoint.h"

namespace bamddpg {
namespace nodes {

TrainerNode::TrainerNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const ParamReader params(private_nh);
  config_ = readArmExperiment(params);
  const int envs = params.positiveInt("envs");
  if (envs > 1 && envs != config_.ensemble.members) {
    throw ParamError("parameter envs (" + std::to_string(envs) + ") must be 1 or equal to members (" +
                     std::to_string(config_.ensemble.members) + "): several environments bind one member each");
  }
  output_dir_ = params.get<std::string>("output_dir", [](const std::string& v) { return !v.empty(); }, "a directory");
  checkpoint_every_ = params.nonNegativeInt("checkpoint_every");
  const double timeout = params.positive("step_timeout");
  const bool publish_transitions = params.get<bool>("publish_transitions");
  dt_ = params.positive("env_dt");
  wait_for_recorder_ = params.get<bool>("wait_for_recorder");

  ensemble_ = std::make_unique<Ensemble>(config_.ensemble);
  replay_ = std::make_unique<CentralReplay>(config_.replay, ArmTask::kStateSize, ArmTask::kActionSize,
                                            config_.ensemble.members, deriveSeed(config_.ensemble.seed, 77));
  for (int k = 0; k < envs; ++k) {
    environments_.push_back(
        std::make_unique<RosArmEnvironment>(nh, "env" + std::to_string(k), k, timeout, publish_transitions));
    environments_.back()->setBetweenSteps([this] { serveSaveRequest(); });
  }
  if (::mkdir(output_dir_.c_str(), 0755) != 0 && errno != EEXIST) {
    throw ParamError("parameter output_dir: cannot create " + output_dir_);
  }
  curve_.open(output_dir_ + "/learning_curve.csv");
  if (!curve_) throw ParamError("parameter output_dir: cannot write into " + output_dir_);
  curve_ << "episode,env,member,steps,return,success,wall_time\n";

  episode_pub_ = private_nh.advertise<EpisodeSummary>("episode", 100);
  save_srv_ = private_nh.advertiseService("save", &TrainerNode::onSave, this);
  ROS_INFO("trainer: %d members, %d environment(s), %d episodes, m/n %.2f, output %s", config_.ensemble.members, envs,
           config_.train.episodes, config_.replay.subsample_ratio, output_dir_.c_str());
}

void TrainerNode::save(const std::string& why) {
  const std::string path = output_dir_ + "/ensemble.ckpt";
  saveCheckpoint(path, *ensemble_);
  ROS_INFO("trainer: saved %s (%s)", path.c_str(), why.c_str());
}

void TrainerNode::serveSaveRequest() {
  std::lock_guard<std::mutex> lock(save_mutex_);
  if (!save_requested_) return;
  try {
    save("save service");
    save_message_ = output_dir_ + "/ensemble.ckpt";
  } catch (const std::exception& e) {
    save_message_ = std::string("failed: ") + e.what();
  }
  save_requested_ = false;
  save_done_ = true;
  saved_.notify_all();
}

bool TrainerNode::onSave(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  std::unique_lock<std::mutex> lock(save_mutex_);
  if (!training_) {
    lock.unlock();
    try {
      save("save service");
      response.success = true;
      response.message = output_dir_ + "/ensemble.ckpt";
    } catch (const std::exception& e) {
      response.success = false;
      response.message = e.what();
    }
    return true;
  }
  save_requested_ = true;
  save_done_ = false;
  const bool done = saved_.wait_for(lock, std::chrono::seconds(30), [this] { return save_done_; });
  response.success = done && save_message_.rfind("failed", 0) != 0;
  response.message = done ? save_message_ : "the training loop did not reach a step boundary within 30 s";
  return true;
}

void TrainerNode::onEpisode(const EpisodeRecord& r) {
  EpisodeSummary summary;
  summary.header.stamp = environments_[static_cast<size_t>(r.environment)]->stamp();
  summary.env = static_cast<uint32_t>(r.environment);
  summary.member = static_cast<uint32_t>(r.member);
  summary.episode = static_cast<uint32_t>(r.episode);
  summary.steps = static_cast<uint32_t>(r.steps);
  summary.total_reward = r.total_reward;
  summary.success = r.success;
  summary.wall_time = r.wall_seconds;
  summary.sim_time = r.steps * dt_;
  episode_pub_.publish(summary);
  curve_ << r.episode << "," << r.environment << "," << r.member << "," << r.steps << "," << r.total_reward << ","
         << r.success << "," << r.wall_seconds << "\n";

  const int done = r.episode + 1;
  const double rate = r.total_steps / std::max(r.wall_seconds, 1e-9);
  const double eta = r.wall_seconds / done * (config_.train.episodes - done);
  ROS_INFO_THROTTLE(2.0, "trainer: episode %d/%d env %d member %d return %.2f%s, %.0f steps/s, ETA %.0f s", done,
                    config_.train.episodes, r.environment, r.member + 1, r.total_reward, r.success ? " (success)" : "",
                    rate, eta);
  if (checkpoint_every_ > 0 && done % checkpoint_every_ == 0 && r.environment == 0) {
    save("every " + std::to_string(checkpoint_every_) + " episodes");
  }
}

void TrainerNode::waitForRecorder() {
  // rosbag record finds the topics a moment after they appear; starting before it subscribed
  // would leave the first episodes out of the bag. Its subscription to our episode topic and to
  // every environment's command topic (beside arm_sim's) is the sign it is ready.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  auto ready = [this] {
    if (episode_pub_.getNumSubscribers() == 0) return false;
    for (const auto& env : environments_) {
      if (env->commandSubscribers() < 2) return false;
    }
    return true;
  };
  while (ros::ok() && !ready() && ros::WallTime::now() < deadline) ros::WallDuration(0.05).sleep();
  if (!ready()) ROS_WARN("trainer: no recorder subscribed within 30 s; training anyway");
}

int TrainerNode::run() {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  if (wait_for_recorder_) waitForRecorder();
  std::vector<Environment*> envs;
  for (auto& e : environments_) envs.push_back(e.get());
  {
    std::lock_guard<std::mutex> lock(save_mutex_);
    training_ = true;
  }
  try {
    trainBamddpg(*ensemble_, *replay_, envs, config_.train, [this](const EpisodeRecord& r) { onEpisode(r); });
  } catch (const Interrupted&) {
    ROS_WARN("trainer: interrupted; saving what was learned");
    save("shutdown");
    return 0;
  } catch (const std::exception& e) {
    ROS_ERROR("trainer: training stopped: %s; saving what was learned", e.what());
    save("after an error");
    return 1;
  }
  {
    std::lock_guard<std::mutex> lock(save_mutex_);
    training_ = false;
  }
  curve_.flush();
  save("training finished");
  if (config_.eval_episodes > 0) {
    try {
      const std::vector<PolicyScore> scores =
          evaluatePolicies(*ensemble_, *environments_.front(), config_.eval_episodes, config_.eval_seed);
      const std::string table = scoresMarkdown(scores);
      std::ofstream(output_dir_ + "/table1.md") << table;
      std::ofstream(output_dir_ + "/table1.json") << scoresJson(scores);
      ROS_INFO("trainer: Table 1 over %d evaluation episodes (same episodes for every policy, no noise):\n%s",
               config_.eval_episodes, table.c_str());
    } catch (const Interrupted&) {
      ROS_WARN("trainer: evaluation interrupted");
    }
  }
  return 0;
}

}  // namespace nodes
}  // namespace bamddpg
