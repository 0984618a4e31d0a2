#include "bamddpg/run/run_spec.h"

#include <algorithm>

namespace bamddpg {

namespace {

RunPlan readPlan(const SettingsReader& settings, int members) {
  RunPlan plan;
  plan.envs = settings.positiveInt("envs");
  if (plan.envs != 1 && plan.envs != members) {
    throw SettingsError(settings.source().describe("envs") + " (" + std::to_string(plan.envs) +
                        ") must be 1 (the members take turns) or members (" + std::to_string(members) +
                        "): several environments bind one member each");
  }
  plan.check_every = settings.nonNegativeInt("check_every");
  plan.keep_rule = keepRuleFromName(settings.oneOf("keep_rule", {"fastest", "latest", "most_members"}));
  plan.keep_partial = settings.get<bool>("keep_partial");
  plan.minutes = settings.nonNegative("minutes");
  plan.step_budget = settings.nonNegativeInt("step_budget");
  return plan;
}

void addPlan(SettingsList& s, const RunPlan& plan) {
  s.insert(s.end(), {{"envs", std::to_string(plan.envs)},
                     {"check_every", std::to_string(plan.check_every)},
                     {"keep_rule", keepRuleName(plan.keep_rule)},
                     {"keep_partial", plan.keep_partial ? "true" : "false"},
                     {"minutes", settingText(plan.minutes)},
                     {"step_budget", std::to_string(plan.step_budget)}});
}

}  // namespace

TorcsRunSpec readTorcsRunSpec(const SettingsReader& settings) {
  TorcsRunSpec spec;
  spec.experiment = readTorcsExperiment(settings);
  const auto tracks = settings.get<std::vector<std::string>>(
      "track",
      [](const std::vector<std::string>& v) {
        return !v.empty() &&
               std::all_of(v.begin(), v.end(), [](const std::string& t) { return t.find('/') != std::string::npos; });
      },
      "category/name, or a list of them");
  setTrainingTracks(spec.experiment.environment, tracks);
  spec.plan = readPlan(settings, spec.experiment.ensemble.members);
  spec.eval_tracks = settings.get<std::vector<std::string>>("eval_tracks");
  spec.eval_steps = settings.positiveInt("eval_steps");
  spec.eval_laps = settings.nonNegativeInt("eval_laps");
  return spec;
}

ArmRunSpec readArmRunSpec(const SettingsReader& settings) {
  ArmRunSpec spec;
  spec.experiment = readArmExperiment(settings);
  spec.plan = readPlan(settings, spec.experiment.ensemble.members);
  spec.check_episodes = settings.positiveInt("check_episodes");
  return spec;
}

SettingsList runSettings(const TorcsRunSpec& spec) {
  SettingsList s = torcsSettings(spec.experiment);
  addPlan(s, spec.plan);
  s.insert(s.end(), {{"eval_tracks", settingList(spec.eval_tracks)},
                     {"eval_steps", std::to_string(spec.eval_steps)},
                     {"eval_laps", std::to_string(spec.eval_laps)}});
  return s;
}

SettingsList runSettings(const ArmRunSpec& spec) {
  SettingsList s = armSettings(spec.experiment);
  addPlan(s, spec.plan);
  s.push_back({"check_episodes", std::to_string(spec.check_episodes)});
  return s;
}

const std::vector<std::string>& torcsNodeOnlyKeys() {
  static const std::vector<std::string> keys{"task",
                                             "resume",
                                             "force",
                                             "accept_changed_settings",
                                             "step_timeout",
                                             "publish_transitions",
                                             "wait_for_recorder",
                                             "bridges_in_trainer"};
  return keys;
}

const std::vector<std::string>& armNodeOnlyKeys() {
  static const std::vector<std::string> keys{
      "task",  "resume", "force", "accept_changed_settings", "step_timeout", "publish_transitions", "wait_for_recorder",
      "env_dt"};
  return keys;
}

}  // namespace bamddpg
