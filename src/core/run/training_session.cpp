#include "bamddpg/run/training_session.h"

#include <filesystem>
#include <map>

#include "bamddpg/util/text_file.h"

namespace bamddpg {

namespace {

// The unquoted value: trainer_node's earlier files quoted their strings.
std::string bare(std::string value) {
  if (value.size() >= 2 && value.front() == '"' && value.back() == '"') value = value.substr(1, value.size() - 2);
  return value;
}

// settingsYaml's lines, one flat "key: value" each: read here rather than with yaml-cpp, which the
// core library (Eigen only) does not link.
std::map<std::string, std::string> savedValues(const std::string& text) {
  std::map<std::string, std::string> values;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    const size_t colon = line.find(": ");
    if (!line.empty() && line[0] != '#' && colon != std::string::npos) {
      values[line.substr(0, colon)] = bare(line.substr(colon + 2));
    }
    start = end + 1;
  }
  return values;
}

TrainingRunConfig runConfig(const Learner& learner, const RunPlan& plan, const RunPlace& place) {
  TrainingRunConfig rc;
  rc.actors_policy = learner.actors_policy;
  rc.directory = place.directory;
  rc.chunk_episodes = plan.check_every;
  rc.minutes = plan.minutes;
  rc.step_budget = plan.step_budget;
  rc.keep_rule = plan.keep_rule;
  rc.keep_partial = plan.keep_partial;
  rc.stop_on_pass = place.stop_on_pass;
  rc.resume = place.resume;
  rc.overwrite = place.overwrite;
  rc.checks_file = place.checks_file;
  rc.keep_every_check = place.keep_every_check;
  return rc;
}

// Before the run is opened: a resume with other settings would go on learning something else
// than the run it continues, under a settings.yaml that no longer describes it.
const RunPlace& checkedPlace(const RunPlace& place, const SettingsList& settings) {
  const std::string path = place.directory + "/" + TrainingSession::kSettingsFile;
  if (!place.resume || place.accept_changed_settings || !std::filesystem::exists(path)) return place;
  const std::vector<std::string> changed = changedSettings(readTextFile(path), settings);
  if (changed.empty()) return place;
  std::string list;
  for (const std::string& line : changed) list += "\n  " + line;
  throw SettingsError("the run in " + place.directory + " started with other settings (" + path +
                      "), its value first:" + list +
                      "\nresume with the run's settings, or accept the change (accept_changed_settings)");
}

}  // namespace

Learner torcsLearner(const TorcsExperimentConfig& c) {
  return {c.ensemble, c.replay, c.train, torcsPolicySettings(c.environment.task)};
}

std::vector<std::string> changedSettings(const std::string& saved, const SettingsList& given) {
  SettingsList now;
  for (const auto& [key, value] : given) now.emplace_back(key, bare(value));
  const std::map<std::string, std::string> values = savedValues(saved);
  std::vector<std::string> changed;
  for (const SettingChange& change : settingChanges(now, SettingsList(values.begin(), values.end()))) {
    if (change.other) changed.push_back(change.key + ": " + *change.other + " -> " + change.value);
  }
  return changed;
}

TrainingSession::TrainingSession(const Learner& learner, const RunPlan& plan, const RunPlace& place,
                                 const SettingsList& settings, std::vector<Environment*> environments,
                                 Validator validator, TrainingRun::CurveColumns columns)
    : ensemble(learner.ensemble),
      replay(learner.replay, ensemble.stateSize(), ensemble.actionSize(), learner.ensemble.members,
             replaySeed(learner.ensemble.seed)),
      run(ensemble, replay, std::move(environments), learner.train,
          runConfig(learner, plan, checkedPlace(place, settings)), std::move(validator), std::move(columns)) {
  if (!run.resumed() || place.accept_changed_settings) {
    writeTextFile(place.directory + "/" + kSettingsFile, settingsYaml(settings, place.written_by));
  }
}

}  // namespace bamddpg
