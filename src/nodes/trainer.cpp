#include "trainer.h"

#include <charconv>
#include <filesystem>

#include "bamddpg/EpisodeSummary.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/util/text_file.h"

namespace bamddpg {
namespace nodes {

namespace {

std::string yamlValue(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      char buffer[64];
      const auto end = std::to_chars(buffer, buffer + sizeof(buffer), static_cast<double>(v)).ptr;
      return std::string(buffer, end);
    }
    case XmlRpc::XmlRpcValue::TypeString: {
      std::string quoted = "\"";
      for (char c : static_cast<std::string>(v))
        quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
      return quoted + "\"";
    }
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string out = "[";
      for (int i = 0; i < v.size(); ++i) out += (i ? ", " : "") + yamlValue(v[i]);
      return out + "]";
    }
    default:
      return "null";  // nothing the trainer reads
  }
}

// The trainer's parameters as it read them, for the run directory (settings.yaml).
std::string parametersYaml(const ros::NodeHandle& private_nh) {
  XmlRpc::XmlRpcValue all;
  std::string out = "# The parameters of " + private_nh.getNamespace() + " this run trained with.\n";
  if (!ros::param::get(private_nh.getNamespace(), all) || all.getType() != XmlRpc::XmlRpcValue::TypeStruct) return out;
  for (auto& [key, value] : all) out += key + ": " + yamlValue(value) + "\n";
  return out;
}

}  // namespace

TrainerNode::TrainerNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) : updater_(nh, private_nh) {
  const ParamReader params(private_nh);
  const std::string task = params.get<std::string>(
      "task", [](const std::string& v) { return v == "arm" || v == "torcs"; }, "arm or torcs");
  EnvironmentParams envs;
  envs.count = params.positiveInt("envs");
  envs.step_timeout_s = params.positive("step_timeout");
  envs.publish_transitions = params.get<bool>("publish_transitions");
  setup_ = task == "arm" ? armTrainerSetup(params, nh, envs) : torcsTrainerSetup(params, nh, envs);
  const int members = setup_.ensemble.members;
  if (envs.count > 1 && envs.count != members) {
    throw ParamError("parameter envs (" + std::to_string(envs.count) + ") must be 1 or equal to members (" +
                     std::to_string(members) + "): several environments bind one member each");
  }
  output_dir_ = params.get<std::string>(
      "output_dir", [](const std::string& v) { return !v.empty(); }, "a directory");
  wait_for_recorder_ = params.get<bool>("wait_for_recorder");

  TrainingRunConfig run;
  run.directory = output_dir_;
  run.chunk_episodes = params.nonNegativeInt("check_every");
  run.minutes = params.get<double>(
      "minutes", [](const double& v) { return v >= 0.0; }, ">= 0 (0: no budget)");
  run.keep_rule = keepRuleFromName(params.get<std::string>(
      "keep_rule",
      [](const std::string& v) {
        try {
          keepRuleFromName(v);
          return true;
        } catch (const std::invalid_argument&) {
          return false;
        }
      },
      "fastest, latest or most_members"));
  run.resume = params.get<bool>("resume");
  run.overwrite = params.get<bool>("force");
  if (run.resume && run.overwrite) throw ParamError("parameters resume and force exclude each other");
  run.checks_file = setup_.checks_file;

  ensemble_ = std::make_unique<Ensemble>(setup_.ensemble);
  replay_ = std::make_unique<CentralReplay>(setup_.replay, ensemble_->stateSize(), ensemble_->actionSize(), members,
                                            replaySeed(setup_.ensemble.seed));
  for (auto& env : setup_.environments) env->setBetweenSteps([this] { serveSaveRequest(); });
  std::vector<Environment*> environments;
  for (auto& e : setup_.environments) environments.push_back(e.get());
  Validator validator;
  if (setup_.validate) {
    const bool judge_members = run.keep_rule == KeepRule::kMostMembers;
    validator = [this, judge_members](Ensemble& e) { return setup_.validate(e, judge_members); };
  }
  try {
    training_run_ = std::make_unique<TrainingRun>(*ensemble_, *replay_, environments, setup_.train, run, validator);
  } catch (const std::runtime_error& e) {
    // A directory holding a run, or a checkpoint that cannot be resumed: say what to set.
    throw ParamError(std::string(e.what()) + " (parameters output_dir, resume, force)");
  }

  // A resumed run keeps the settings file of its start; a new run writes its own.
  if (!training_run_->resumed()) writeTextFile(output_dir_ + "/settings.yaml", parametersYaml(private_nh));

  episode_pub_ = private_nh.advertise<EpisodeSummary>("episode", 100);
  save_srv_ = private_nh.advertiseService("save", &TrainerNode::onSave, this);
  updater_.setHardwareID("trainer");
  updater_.add("Training", this, &TrainerNode::diagnose);
  diagnostics_timer_ =
      nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.update(); });
  ROS_INFO("trainer: %s, %d members, %d environment(s), %d episodes, m/n %.2f, output %s%s", task.c_str(), members,
           envs.count, setup_.train.episodes, setup_.replay.subsample_ratio, output_dir_.c_str(),
           training_run_->resumed() ? " (resumed)" : "");
  if (training_run_->resumed()) {
    ROS_INFO("trainer: resumed after %d episodes, %.1f s of training", training_run_->state().episode,
             training_run_->state().wall_seconds);
  }
}

void TrainerNode::save(const std::string& why) {
  const std::string path = output_dir_ + "/ensemble.ckpt";
  saveCheckpoint(path, *ensemble_);
  saveActors(output_dir_ + "/actors.ckpt", *ensemble_);  // what driving needs, a tenth of the size
  ROS_INFO("trainer: saved %s and actors.ckpt (%s)", path.c_str(), why.c_str());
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
  const RosEnvironment& env = *setup_.environments[static_cast<size_t>(r.environment)];
  summary.header.stamp = env.stamp();
  summary.env = static_cast<uint32_t>(r.environment);
  summary.member = static_cast<uint32_t>(r.member);
  summary.episode = static_cast<uint32_t>(r.episode);
  summary.steps = static_cast<uint32_t>(r.steps);
  summary.total_reward = r.total_reward;
  summary.success = r.success;
  summary.wall_time = r.wall_seconds;
  summary.sim_time = r.steps * env.stepSeconds();
  const UpdateTotals& updates = training_run_->episodeLearning();
  summary.critic_loss = updates.meanCriticLoss();
  summary.mean_q = updates.meanQ();
  summary.actor_q = updates.meanActorQ();
  summary.noise_scale = r.noise_scale;
  summary.replay_size = static_cast<uint64_t>(replay_->size());
  summary.updates = static_cast<uint64_t>(training_run_->state().updates);
  episode_pub_.publish(summary);
  episodes_done_ = r.episode + 1;
  updates_done_ = training_run_->state().updates;
  replay_size_ = static_cast<long>(replay_->size());

  const int done = r.episode + 1;
  const double rate = r.total_steps / std::max(r.wall_seconds, 1e-9);
  const double eta = r.wall_seconds / done * (setup_.train.episodes - done);
  // The share of the wall time with an update running: what is left went to the environments.
  const double learning = 100.0 * ensemble_->learningSeconds() / std::max(r.wall_seconds, 1e-9);
  ROS_INFO_THROTTLE(2.0,
                    "trainer: episode %d/%d env %d member %d return %.2f%s, %.0f steps/s, updates running %.0f%%, "
                    "ETA %.0f s",
                    done, setup_.train.episodes, r.environment, r.member + 1, r.total_reward,
                    r.success ? " (success)" : "", rate, learning, eta);
}

void TrainerNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::max(std::chrono::duration<double>(now - last_report_).count(), 1e-9);
  const long episodes = episodes_done_, updates = updates_done_;
  status.addf("episodes", "%ld", episodes);
  status.addf("episodes per second", "%.2f", (episodes - last_episodes_) / seconds);
  status.addf("member updates per second", "%.1f", (updates - last_updates_) / seconds);
  status.addf("replay size", "%ld", static_cast<long>(replay_size_));
  last_report_ = now;
  last_episodes_ = episodes;
  last_updates_ = updates;
  std::error_code error;
  const auto written = std::filesystem::last_write_time(training_run_->path(TrainingRun::kCheckpoint), error);
  if (error) {
    status.add("seconds since the last checkpoint", "none yet");
  } else {
    status.addf("seconds since the last checkpoint", "%.0f",
                std::chrono::duration<double>(std::filesystem::file_time_type::clock::now() - written).count());
  }
  status.summary(diagnostic_msgs::DiagnosticStatus::OK, episodes > 0 ? "training" : "starting");
}

void TrainerNode::onCheck(const CheckRecord& check) {
  const RunState& state = training_run_->state();
  const bool best = state.best + 1 == static_cast<int>(state.checks.size());
  std::string members;
  if (check.result.members > 0) {
    members = ", " + std::to_string(check.result.members_passed) + " of " + std::to_string(check.result.members) +
              " subpolicies passed alone";
  }
  ROS_INFO("trainer: validation after %d episodes: %s after %.0f steps, total reward %.1f%s%s", check.episode,
           check.result.passed ? "passed" : "not passed", check.result.steps, check.result.total_reward,
           members.c_str(), best ? "; kept as best_actors.ckpt" : "");
}

void TrainerNode::waitForRecorder() {
  // rosbag record finds the topics a moment after they appear; starting before it subscribed
  // would leave the first episodes out of the bag. Its subscription to our episode topic and to
  // every environment's command topic (beside arm_sim's) is the sign it is ready.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  auto ready = [this] {
    if (episode_pub_.getNumSubscribers() == 0) return false;
    for (const auto& env : setup_.environments) {
      if (env->commandSubscribers() < 2) return false;
    }
    return true;
  };
  while (ros::ok() && !ready() && ros::WallTime::now() < deadline) ros::WallDuration(0.05).sleep();
  if (!ready()) ROS_WARN("trainer: no recorder subscribed within 30 s; training anyway");
}

void TrainerNode::evaluate() {
  if (!setup_.evaluate) return;
  try {
    const std::string best_path = training_run_->path(TrainingRun::kBestActors);
    if (training_run_->state().best >= 0) {
      Ensemble best(ensembleConfigFor(inspectCheckpoint(best_path)));
      loadCheckpoint(best_path, best);
      const std::string table = setup_.evaluate(best, output_dir_ + "/best");
      ROS_INFO("trainer: evaluation of best_actors.ckpt (no noise):\n%s", table.c_str());
    }
    const std::string table = setup_.evaluate(*ensemble_, output_dir_ + "/last");
    ROS_INFO("trainer: evaluation of the last ensemble (no noise):\n%s", table.c_str());
  } catch (const Interrupted&) {
    ROS_WARN("trainer: evaluation interrupted");
  }
}

int TrainerNode::run() {
  ros::AsyncSpinner spinner(2);
  spinner.start();
  if (wait_for_recorder_) waitForRecorder();
  {
    std::lock_guard<std::mutex> lock(save_mutex_);
    training_ = true;
  }
  try {
    training_run_->run([this](const EpisodeRecord& r) { onEpisode(r); }, [this](const CheckRecord& c) { onCheck(c); });
  } catch (const Interrupted&) {
    ROS_WARN("trainer: interrupted; saving what was learned (resume:=true goes on from the last checkpoint)");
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
  save("training finished");
  ROS_INFO("trainer: where the training time went (%s):\n%s", TrainingRun::kTimeBreakdown,
           training_run_->timeBreakdown().c_str());
  if (training_run_->state().best < 0 && !training_run_->state().checks.empty()) {
    ROS_WARN("trainer: no validation passed: no best_actors.ckpt");
  }
  evaluate();
  return 0;
}

}  // namespace nodes
}  // namespace bamddpg
