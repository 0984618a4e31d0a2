// The one factory of a training run, for the tools and trainer_node alike: the ensemble and the
// replay its settings describe, the TrainingRun over the caller's environments in its directory,
// and the directory's settings.yaml (written when the run starts; a resume must be given the
// settings the run started with).
#pragma once

#include <string>
#include <vector>

#include "bamddpg/learning/central_replay.h"
#include "bamddpg/learning/ensemble.h"
#include "bamddpg/run/run_spec.h"
#include "bamddpg/run/training_run.h"

namespace bamddpg {

// Where a run lives and how this process takes it up: nothing here changes what it learns, so
// none of it goes into settings.yaml.
struct RunPlace {
  std::string directory;
  bool resume = false;
  bool overwrite = false;  // without resume: start over in a directory that holds a run
  bool stop_on_pass = false;
  bool keep_every_check = false;
  // A resume given settings other than the ones in the directory's settings.yaml goes on with
  // them (and the file is rewritten) instead of being refused.
  bool accept_changed_settings = false;
  std::string checks_file = "checks.csv";
  std::string written_by;  // settings.yaml's first line names it
};

// What a learner is: its ensemble, replay and training settings (as read by run_settings.h), and
// the policy settings its actors files store (torcsPolicySettings; none for the arm).
struct Learner {
  EnsembleConfig ensemble;
  ReplayConfig replay;
  TrainConfig train;
  SettingsList actors_policy;
};

// A TORCS run's learner, for the tool and trainer_node alike.
Learner torcsLearner(const TorcsExperimentConfig& experiment);

class TrainingSession {
 public:
  static constexpr const char* kSettingsFile = "settings.yaml";

  // Throws SettingsError when a resume is given settings other than the run's (listing each key
  // with both values) unless place.accept_changed_settings, and what TrainingRun throws.
  TrainingSession(const Learner& learner, const RunPlan& plan, const RunPlace& place, const SettingsList& settings,
                  std::vector<Environment*> environments, Validator validator, TrainingRun::CurveColumns columns = {});

  Ensemble ensemble;
  CentralReplay replay;
  TrainingRun run;
};

// The keys of `given` whose value differs from the one in `saved` (a settings.yaml's text), as
// "key: saved -> given" lines; keys only one side has are not compared (an older run's file).
std::vector<std::string> changedSettings(const std::string& saved, const SettingsList& given);

// The validation the plan's keep rule needs of validateBySuccess: the subpolicies are judged too
// for most_members.
inline bool judgeMembers(const RunPlan& plan) { return plan.keep_rule == KeepRule::kMostMembers; }

}  // namespace bamddpg
