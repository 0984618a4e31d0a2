#include "bamddpg/run/training_run.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/util/text_file.h"

namespace bamddpg {

KeepRule keepRuleFromName(const std::string& name) {
  if (name == "fastest") return KeepRule::kFastest;
  if (name == "latest") return KeepRule::kLatest;
  if (name == "most_members") return KeepRule::kMostMembers;
  throw std::invalid_argument("keep rule '" + name + "': expected fastest, latest or most_members");
}

const char* keepRuleName(KeepRule rule) {
  switch (rule) {
    case KeepRule::kFastest:
      return "fastest";
    case KeepRule::kLatest:
      return "latest";
    case KeepRule::kMostMembers:
      return "most_members";
  }
  return "?";
}

Validation validateBySuccess(Ensemble& ensemble, Environment& environment, int episodes, uint64_t seed, bool members) {
  return validateOnEach(
      ensemble, 1, [&environment](int) -> Environment& { return environment; }, episodes, seed, members);
}

Validation validateOnEach(Ensemble& ensemble, int count, const std::function<Environment&(int)>& environment,
                          int episodes, uint64_t seed, bool members, int failures_allowed) {
  // The environments `policy` succeeds on, until more than `allowed` failed, adding up its steps
  // and reward into `v`.
  const auto successes = [&](int policy, int allowed, Validation* v) {
    int passed = 0;
    for (int i = 0, failed = 0; i < count && failed <= allowed; ++i) {
      const PolicyScore score = evaluatePolicy(ensemble, environment(i), policy, episodes, seed);
      if (v != nullptr) {
        v->steps += score.average_steps;
        v->total_reward += score.total_reward;
      }
      if (score.successes == episodes) {
        ++passed;
      } else {
        ++failed;
      }
    }
    return passed;
  };
  Validation v;
  v.environments = count;
  v.environments_passed = successes(ensemble.size(), std::max(failures_allowed, 0), &v);
  v.passed = v.environments_passed == count;
  if (v.passed && members) {
    for (int member = 0; member < ensemble.size(); ++member) v.members_passed += successes(member, 0, nullptr) == count;
    v.members = ensemble.size();
  }
  return v;
}

bool replacesBest(KeepRule rule, const Validation& candidate, const Validation* best, bool keep_partial) {
  if (!candidate.passed) {
    // Of partial validations, the most environments passed; of equals the latest (the most training).
    return keep_partial && candidate.environments_passed > 0 &&
           (best == nullptr || (!best->passed && candidate.environments_passed >= best->environments_passed));
  }
  if (best == nullptr || !best->passed) return true;
  switch (rule) {
    case KeepRule::kFastest:
      return candidate.steps < best->steps;
    case KeepRule::kLatest:
      return true;
    case KeepRule::kMostMembers:
      return candidate.members_passed >= best->members_passed;
  }
  return false;
}

int failuresAllowed(const Validation* best, bool keep_partial) {
  if (!keep_partial || (best != nullptr && best->passed)) return 0;
  if (best == nullptr) return std::numeric_limits<int>::max();
  return best->environments - best->environments_passed;  // one more, and it cannot tie the best
}

void TrainingRunConfig::validate() const {
  if (directory.empty()) throw std::invalid_argument("training run: no directory");
  if (chunk_episodes < 0) throw std::invalid_argument("training run: chunk_episodes must be >= 0");
  if (!(minutes >= 0.0)) throw std::invalid_argument("training run: minutes must be >= 0");
  if (step_budget < 0) throw std::invalid_argument("training run: step_budget must be >= 0");
  if (resume && overwrite) throw std::invalid_argument("training run: resume and overwrite exclude each other");
}

std::string RunState::serialize() const {
  std::ostringstream out;
  out << std::setprecision(17);
  out << "episode " << episode << "\ntotal_steps " << total_steps << "\nupdates " << updates << "\nwall_seconds "
      << wall_seconds << "\nfirst_pass " << first_pass << "\nbest " << best << "\n";
  for (const CheckRecord& c : checks) {
    out << "check " << c.episode << " " << c.total_steps << " " << (c.result.passed ? 1 : 0) << " " << c.result.steps
        << " " << c.result.total_reward << " " << c.wall_seconds << " " << c.result.members_passed << " "
        << c.result.members << " " << c.result.environments_passed << " " << c.result.environments << "\n";
  }
  return out.str();
}

RunState RunState::parse(const std::string& text) {
  RunState s;
  std::istringstream in(text);
  std::string key;
  auto fail = [](const std::string& what) { throw std::invalid_argument("run state: " + what); };
  for (const char* expected : {"episode", "total_steps", "updates", "wall_seconds", "first_pass", "best"}) {
    if (!(in >> key) || key != expected) fail(std::string("expected '") + expected + "'");
    const bool read = key == "episode"        ? static_cast<bool>(in >> s.episode)
                      : key == "total_steps"  ? static_cast<bool>(in >> s.total_steps)
                      : key == "updates"      ? static_cast<bool>(in >> s.updates)
                      : key == "wall_seconds" ? static_cast<bool>(in >> s.wall_seconds)
                      : key == "first_pass"   ? static_cast<bool>(in >> s.first_pass)
                                              : static_cast<bool>(in >> s.best);
    if (!read) fail("no value for '" + key + "'");
  }
  // One check per line.
  std::string line;
  std::getline(in, line);  // the rest of the last key's line
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    if (!(fields >> key)) continue;
    if (key != "check") fail("unexpected '" + key + "'");
    CheckRecord c;
    int passed = 0;
    if (!(fields >> c.episode >> c.total_steps >> passed >> c.result.steps >> c.result.total_reward >>
          c.wall_seconds)) {
      fail("a malformed check");
    }
    // Six fields: written before members were validated; eight: before environments were counted.
    if (fields >> c.result.members_passed) {
      if (!(fields >> c.result.members) || c.result.members_passed < 0 || c.result.members_passed > c.result.members) {
        fail("a malformed check");
      }
      if (fields >> c.result.environments_passed &&
          (!(fields >> c.result.environments) || c.result.environments_passed < 0 ||
           c.result.environments_passed > c.result.environments)) {
        fail("a malformed check");
      }
    }
    c.result.passed = passed != 0;
    s.checks.push_back(c);
  }
  const int checks = static_cast<int>(s.checks.size());
  if (s.episode < 0 || s.total_steps < 0 || s.first_pass < -1 || s.first_pass >= checks || s.best < -1 ||
      s.best >= checks) {
    fail("values out of range");
  }
  return s;
}

namespace {

bool exists(const std::string& path) { return std::filesystem::exists(path); }

// A writer killed between creating and renaming leaves NAME.tmp.PID behind: never loaded, removed here.
void removeStaleTemporaries(const std::string& directory) {
  std::error_code error;
  std::vector<std::filesystem::path> stale;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) stale.push_back(entry.path());
  }
  for (const auto& path : stale) std::filesystem::remove(path, error);
}

// Keeps the header and the lines whose first field (an episode) is below `limit`: after a resume
// the episodes the checkpoint does not hold are run again and logged once.
void cutCsv(const std::string& path, int limit) {
  if (!exists(path)) return;
  std::istringstream in(readTextFile(path));
  std::string line, kept;
  for (bool header = true; std::getline(in, line); header = false) {
    if (!header) {
      try {
        if (std::stoi(line.substr(0, line.find(','))) >= limit) continue;
      } catch (const std::exception&) {
        continue;  // a line cut off by the kill
      }
    }
    kept += line + "\n";
  }
  writeTextFile(path, kept);
}

}  // namespace

TrainingRun::TrainingRun(Ensemble& ensemble, CentralReplay& replay, std::vector<Environment*> environments,
                         TrainConfig train, TrainingRunConfig config, Validator validator, CurveColumns columns)
    : lock_((config.validate(), config.directory)),
      ensemble_(ensemble),
      replay_(replay),
      environments_(std::move(environments)),
      train_(std::move(train)),
      config_(std::move(config)),
      validator_(std::move(validator)),
      columns_(std::move(columns)) {
  config_.validate();
  train_.validate();
  if (config_.resume) {
    std::string text;
    loadCheckpoint(path(kCheckpoint), ensemble_, &replay_, &text);
    try {
      state_ = RunState::parse(text);
    } catch (const std::invalid_argument& e) {
      throw CheckpointError("checkpoint " + path(kCheckpoint) + ": " + e.what());
    }
    resumed_ = true;
    wall_offset_ = state_.wall_seconds;
    cutCsv(path(kCurve), state_.episode);
    cutCsv(path(config_.checks_file.c_str()), state_.episode + 1);
  } else {
    if (!config_.overwrite && (exists(path(kCheckpoint)) || exists(path(kCurve)))) {
      throw std::runtime_error("training run: " + config_.directory +
                               " holds a run already: resume it, or start over explicitly (resume / overwrite)");
    }
    std::error_code error;
    std::filesystem::create_directories(config_.directory, error);
    if (error) throw std::runtime_error("training run: cannot create " + config_.directory + ": " + error.message());
    for (const char* file : {kCheckpoint, kBestActors, kFirstPassActors, kLastActors}) std::remove(path(file).c_str());
  }
  removeStaleTemporaries(config_.directory);
  openLogs();
  start_ = std::chrono::steady_clock::now();
}

void TrainingRun::openLogs() {
  const auto mode = resumed_ ? std::ios::app : std::ios::trunc;
  curve_.open(path(kCurve), std::ios::out | mode);
  checks_.open(path(config_.checks_file.c_str()), std::ios::out | mode);
  if (!curve_ || !checks_) throw std::runtime_error("training run: cannot write into " + config_.directory);
  if (!resumed_) {
    curve_ << "episode,env,member,steps,return,success" << columns_.header
           << ",critic_loss,mean_q,actor_q,noise_scale,replay_size,updates,total_steps,wall_time" << std::endl;
    checks_ << "episode,total_steps,passed,steps,total_reward,wall_time,members_passed,members,environments_passed,"
               "environments"
            << std::endl;
  }
  curve_ << std::setprecision(10);
  checks_ << std::setprecision(10);
}

double TrainingRun::elapsed() const { return wall_offset_ + sessionSeconds(); }

double TrainingRun::sessionSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string TrainingRun::timeBreakdown() const {
  return profileKeyValues(profile_, sessionSeconds(),
                          WorkerTimes{ensemble_.learningSeconds(), ensemble_.updateSeconds(), ensemble_.threads()});
}

void TrainingRun::saveActorsOrWarn(const std::string& file) {
  try {
    saveActors(file, ensemble_, config_.actors_policy);
  } catch (const CheckpointError& e) {
    std::fprintf(stderr, "training run: %s; training goes on\n", e.what());
  }
}

void TrainingRun::checkpoint() {
  state_.wall_seconds = elapsed();
  const std::string text = state_.serialize();
  try {
    saveCheckpoint(path(kCheckpoint), ensemble_, &replay_, &text);
  } catch (const CheckpointError& e) {
    // The previous checkpoint is still whole (writes go to a temporary first): go on training.
    std::fprintf(stderr, "training run: %s; training goes on, the previous checkpoint stays\n", e.what());
  }
}

void TrainingRun::afterChunk(const std::function<void(const CheckRecord&)>& on_check) {
  PartTimer timer;
  if (validator_ && config_.chunk_episodes > 0) {
    CheckRecord check;
    check.episode = state_.episode;
    check.total_steps = state_.total_steps;
    const Validation* best = state_.best >= 0 ? &state_.checks[static_cast<size_t>(state_.best)].result : nullptr;
    check.result = validator_(ensemble_, failuresAllowed(best, config_.keep_partial));
    timer.lap(profile_.validation_s);
    check.wall_seconds = elapsed();
    const bool improved = replacesBest(config_.keep_rule, check.result, best, config_.keep_partial);
    state_.checks.push_back(check);
    const int index = static_cast<int>(state_.checks.size()) - 1;
    if (check.result.passed && state_.first_pass < 0) {
      state_.first_pass = index;
      saveActorsOrWarn(path(kFirstPassActors));
    }
    if (improved) {
      state_.best = index;
      saveActorsOrWarn(path(kBestActors));
    }
    if (config_.keep_every_check) {
      std::error_code error;
      std::filesystem::create_directories(config_.directory + "/checks", error);
      saveActorsOrWarn(config_.directory + "/checks/actors_" + std::to_string(check.episode) + ".ckpt");
    }
    checks_ << check.episode << "," << check.total_steps << "," << (check.result.passed ? 1 : 0) << ","
            << check.result.steps << "," << check.result.total_reward << "," << check.wall_seconds << ","
            << check.result.members_passed << "," << check.result.members << "," << check.result.environments_passed
            << "," << check.result.environments << std::endl;
    timer.lap(profile_.checkpoints_s);
    if (on_check) on_check(check);
    timer.lap(profile_.episode_ends_s);
  }
  checkpoint();
  saveActorsOrWarn(path(kLastActors));
  timer.lap(profile_.checkpoints_s);
}

void TrainingRun::run(const EpisodeCallback& on_episode, const std::function<void(const CheckRecord&)>& on_check,
                      const std::function<void()>& between_rounds) {
  const int chunk = config_.chunk_episodes > 0 ? config_.chunk_episodes : std::max(train_.episodes, 1);
  auto budget_left = [&] {
    return (config_.minutes == 0.0 || elapsed() < config_.minutes * 60.0) &&
           (config_.step_budget == 0 || state_.total_steps < config_.step_budget);
  };
  auto stopped_on_pass = [&] { return config_.stop_on_pass && state_.first_pass >= 0; };
  while (state_.episode < train_.episodes && budget_left() && !stopped_on_pass()) {
    TrainConfig part = train_;
    part.first_episode = state_.episode;
    part.episodes = std::min(chunk, train_.episodes - state_.episode);
    trainBamddpg(
        ensemble_, replay_, environments_, part,
        [&](const EpisodeRecord& r) {
          state_.total_steps += r.steps;
          EpisodeRecord record = r;
          record.total_steps = state_.total_steps;
          record.wall_seconds = elapsed();
          // The members' updates during this episode (with several environments, since the last one ended).
          episode_learning_ = ensemble_.takeUpdateTotals();
          const UpdateTotals& learning = episode_learning_;
          state_.updates += learning.critic_steps;
          curve_ << record.episode << "," << record.environment << "," << record.member << "," << record.steps << ","
                 << record.total_reward << "," << (record.success ? 1 : 0)
                 << (columns_.values ? columns_.values(record) : std::string()) << "," << learning.meanCriticLoss()
                 << "," << learning.meanQ() << "," << learning.meanActorQ() << "," << record.noise_scale << ","
                 << replay_.size() << "," << state_.updates << "," << record.total_steps << "," << record.wall_seconds
                 << std::endl;
          if (on_episode) on_episode(record);
        },
        &profile_, between_rounds);
    PartTimer timer;
    ensemble_.synchronize();
    timer.lap(profile_.update_wait_s);
    state_.episode += part.episodes;
    afterChunk(on_check);
  }
  try {
    writeTextFile(path(kTimeBreakdown), timeBreakdown());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "training run: %s\n", e.what());
  }
}

}  // namespace bamddpg
