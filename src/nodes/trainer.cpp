#include "trainer.h"

#include <filesystem>

#include "bamddpg/EpisodeSummary.h"
#include "bamddpg/learning/checkpoint.h"
#include "wait_for_recorder.h"

namespace bamddpg {
namespace nodes {

RunPlace TrainerNode::runPlace(const ParamReader& params) const {
  RunPlace place;
  place.directory = output_dir_;
  place.resume = params.get<bool>("resume");
  place.overwrite = params.get<bool>("force");
  if (place.resume && place.overwrite) throw ParamError("parameters resume and force exclude each other");
  place.accept_changed_settings = params.get<bool>("accept_changed_settings");
  place.checks_file = setup_.checks_file;
  place.written_by = "trainer_node";
  return place;
}

Validator TrainerNode::validator() const {
  if (!setup_.validate) return {};
  const bool members = judgeMembers(setup_.plan);
  return [this, members](Ensemble& e, int failures_allowed) { return setup_.validate(e, members, failures_allowed); };
}

TrainerNode::TrainerNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) : updater_(nh, private_nh) {
  const ParamReader params(private_nh);
  const std::string task = params.get<std::string>(
      "task", [](const std::string& v) { return v == "arm" || v == "torcs"; }, "arm or torcs");
  const EnvironmentParams envs{params.positive("step_timeout"), params.get<bool>("publish_transitions")};
  setup_ = task == "arm" ? armTrainerSetup(params, nh, envs) : torcsTrainerSetup(params, nh, envs);
  output_dir_ = params.get<std::string>(
      "output_dir", [](const std::string& v) { return !v.empty(); }, "a directory");
  wait_for_recorder_ = params.get<bool>("wait_for_recorder");
  const RunPlace place = runPlace(params);
  std::vector<Environment*> environments;
  for (auto& env : setup_.environments) environments.push_back(env.get());
  try {
    session_ = std::make_unique<TrainingSession>(setup_.learner, setup_.plan, place, setup_.settings, environments,
                                                 validator());
  } catch (const std::runtime_error& e) {
    // A directory holding a run, or a checkpoint that cannot be resumed: say what to set.
    throw ParamError(std::string(e.what()) + " (parameters output_dir, resume, force)");
  }
  episode_pub_ = private_nh.advertise<EpisodeSummary>("episode", 100);
  save_srv_ = private_nh.advertiseService("save", &TrainerNode::onSave, this);
  updater_.setHardwareID("trainer");
  updater_.add("Training", this, &TrainerNode::diagnose);
  diagnostics_timer_ =
      nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { updater_.update(); });
  const TrainingRun& run = session_->run;
  ROS_INFO("trainer: %s, %d members, %d environment(s), %d episodes, m/n %.2f, output %s%s", task.c_str(),
           setup_.learner.ensemble.members, setup_.plan.envs, setup_.learner.train.episodes,
           setup_.learner.replay.subsample_ratio, output_dir_.c_str(), run.resumed() ? " (resumed)" : "");
  if (run.resumed()) {
    ROS_INFO("trainer: resumed after %d episodes, %.1f s of training", run.state().episode, run.state().wall_seconds);
  }
}

void TrainerNode::save(const std::string& why) {
  const std::string path = output_dir_ + "/ensemble.ckpt";
  saveCheckpoint(path, session_->ensemble);
  // What driving needs, a tenth of the size.
  saveActors(output_dir_ + "/actors.ckpt", session_->ensemble, setup_.learner.actors_policy);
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
  const UpdateTotals& updates = session_->run.episodeLearning();
  summary.critic_loss = updates.meanCriticLoss();
  summary.mean_q = updates.meanQ();
  summary.actor_q = updates.meanActorQ();
  summary.noise_scale = r.noise_scale;
  summary.replay_size = static_cast<uint64_t>(session_->replay.size());
  summary.updates = static_cast<uint64_t>(session_->run.state().updates);
  episode_pub_.publish(summary);
  episodes_done_ = r.episode + 1;
  updates_done_ = session_->run.state().updates;
  replay_size_ = static_cast<long>(session_->replay.size());

  const int done = r.episode + 1;
  const double rate = r.total_steps / std::max(r.wall_seconds, 1e-9);
  const double eta = r.wall_seconds / done * (setup_.learner.train.episodes - done);
  // The share of the wall time with an update running: what is left went to the environments.
  const double learning = 100.0 * session_->ensemble.learningSeconds() / std::max(r.wall_seconds, 1e-9);
  ROS_INFO_THROTTLE(2.0,
                    "trainer: episode %d/%d env %d member %d return %.2f%s, %.0f steps/s, updates running %.0f%%, "
                    "ETA %.0f s",
                    done, setup_.learner.train.episodes, r.environment, r.member + 1, r.total_reward,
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
  uint64_t non_finite = 0;
  for (const auto& env : setup_.environments) non_finite += env->nonFiniteStates();
  status.addf("states not finite (episodes cut, races replaced)", "%lu", static_cast<unsigned long>(non_finite));
  last_report_ = now;
  last_episodes_ = episodes;
  last_updates_ = updates;
  std::error_code error;
  const auto written = std::filesystem::last_write_time(session_->run.path(TrainingRun::kCheckpoint), error);
  if (error) {
    status.add("seconds since the last checkpoint", "none yet");
  } else {
    status.addf("seconds since the last checkpoint", "%.0f",
                std::chrono::duration<double>(std::filesystem::file_time_type::clock::now() - written).count());
  }
  status.summary(diagnostic_msgs::DiagnosticStatus::OK, episodes > 0 ? "training" : "starting");
}

void TrainerNode::onCheck(const CheckRecord& check) {
  const RunState& state = session_->run.state();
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
  // Its subscription to our episode topic and to every environment's command topic (beside
  // arm_sim's) is the sign it is ready.
  const bool ready = nodes::waitForRecorder([this] {
    if (episode_pub_.getNumSubscribers() == 0) return false;
    for (const auto& env : setup_.environments) {
      if (env->commandSubscribers() < 2) return false;
    }
    return true;
  });
  if (!ready) ROS_WARN("trainer: no recorder subscribed within 30 s; training anyway");
}

void TrainerNode::evaluate() {
  if (!setup_.evaluate) return;
  try {
    const std::string best_path = session_->run.path(TrainingRun::kBestActors);
    if (session_->run.state().best >= 0) {
      Ensemble best(ensembleConfigFor(inspectCheckpoint(best_path)));
      loadCheckpoint(best_path, best);
      const std::string table = setup_.evaluate(best, output_dir_ + "/best");
      ROS_INFO("trainer: evaluation of best_actors.ckpt (no noise):\n%s", table.c_str());
    }
    const std::string table = setup_.evaluate(session_->ensemble, output_dir_ + "/last");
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
    // Saves requested meanwhile are served between rounds of steps, where no update runs: a save
    // from inside an environment's step could read a member that another environment's worker writes.
    session_->run.run([this](const EpisodeRecord& r) { onEpisode(r); }, [this](const CheckRecord& c) { onCheck(c); },
                      [this] { serveSaveRequest(); });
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
           session_->run.timeBreakdown().c_str());
  if (session_->run.state().best < 0 && !session_->run.state().checks.empty()) {
    ROS_WARN("trainer: no validation passed: no best_actors.ckpt");
  }
  evaluate();
  return 0;
}

}  // namespace nodes
}  // namespace bamddpg
