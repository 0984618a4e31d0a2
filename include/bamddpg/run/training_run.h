// A training run: Algorithm 1 in chunks of episodes, a validation of the aggregate after each
// chunk, the best validated ensemble kept, a full checkpoint (networks, targets, optimisers,
// random streams, replay with its bootstrap subsamples, and the run's own state) after each chunk,
// and the learning curve, all in one run directory. A run killed at any moment and resumed from
// that directory ends with exactly the actors of a run that was never interrupted: training is
// deterministic, and the episodes after the last checkpoint are run again.
#pragma once

#include <chrono>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "bamddpg/learning/central_replay.h"
#include "bamddpg/learning/ensemble.h"
#include "bamddpg/learning/train.h"
#include "bamddpg/learning/training_profile.h"
#include "bamddpg/run/run_lock.h"
#include "bamddpg/util/settings.h"

namespace bamddpg {

// Which passed validation a run keeps as its best (best_actors.ckpt).
enum class KeepRule {
  kFastest,  // the fewest steps (the fastest lap, the quickest reach)
  // The most recent: the most training, the least chance to have drifted since. The default: on
  // the TORCS sweep it generalised best (docs/experiments/seed_sweeps.md, "which lap check to keep").
  kLatest,
  kMostMembers,  // the most subpolicies passing as well; of equals the most recent
};
KeepRule keepRuleFromName(const std::string& name);  // "fastest", "latest", "most_members"
const char* keepRuleName(KeepRule rule);

struct TrainingRunConfig {
  std::string directory;
  // Episodes per chunk: after each, a validation and a checkpoint (0: one chunk, no validation).
  int chunk_episodes = 9;
  double minutes = 0.0;  // wall-time budget over all resumes (0: none)
  // Environment steps over all resumes (0: none): the run stops at the end of the first chunk that
  // reaches them, so that a budget in steps (a replay buffer wrapped k times) is the same on any load.
  long step_budget = 0;
  bool stop_on_pass = false;  // stop after the first passed validation
  bool resume = false;        // go on from the directory's checkpoint
  // Without resume, a directory that already holds a run is refused unless this is set.
  bool overwrite = false;
  std::string checks_file = "checks.csv";  // the validations, one line each
  KeepRule keep_rule = KeepRule::kLatest;
  // With no validation passed yet, keep the one whose aggregate passed the most environments (a
  // lap check's tracks; of equals the latest), so that a run lapping all but a hard training track
  // keeps something; a passed validation replaces it, and no partial one replaces a passed one.
  bool keep_partial = false;
  // Also keep every validated ensemble's actors (checks/actors_EPISODE.ckpt, 250 KB each for
  // TORCS), so that a sweep can compare rules for which one to keep after the fact.
  bool keep_every_check = false;
  // Stored in every actors file the run writes: how its actors act (checkpoint_policy.h).
  SettingsList actors_policy;
  void validate() const;
};

struct Validation {
  bool passed = false;  // the aggregate's
  double steps = 0.0;
  double total_reward = 0.0;
  int members_passed = 0;  // of `members` subpolicies validated alone (0 of 0: not validated)
  int members = 0;
  // The environments (a lap check's tracks) the aggregate passed, and how many it was to drive: it
  // stops early once it can no longer be kept, so the count may be of fewer than all.
  int environments_passed = 0;
  int environments = 0;
};
// Validates the ensemble (without changing it) and may stop once more than `failures_allowed`
// environments failed (a validation that failed more could not be kept); the config's keep rule
// says which validation is the best.
using Validator = std::function<Validation(Ensemble&, int failures_allowed)>;
// The usual validation: the aggregate drives `episodes` episodes without noise (reset seeds from
// `seed`) and passes when every one is a success (a completed lap, a reached goal); its steps are
// the average. With `members`, when the aggregate passes, each subpolicy is judged alone the same way.
Validation validateBySuccess(Ensemble& ensemble, Environment& environment, int episodes, uint64_t seed, bool members);
// The same on `count` environments in turn (a lap of each of several training tracks;
// `environment(i)` gives the i-th, valid until the next call): the aggregate passes when it passed
// on every one (it stops when more than `failures_allowed` failed), its steps and reward are the
// sums, and a subpolicy passes when it passed every one.
Validation validateOnEach(Ensemble& ensemble, int count, const std::function<Environment&(int)>& environment,
                          int episodes, uint64_t seed, bool members, int failures_allowed = 0);
// A lap check of each of `tracks` in one environment whose setTrack(track) moves its next races
// there (TorcsEnvironment in one process, RosTorcsEnvironment over ROS): one episode per track.
template <class TrackEnvironment>
Validation validateOnTracks(Ensemble& ensemble, TrackEnvironment& environment, const std::vector<std::string>& tracks,
                            bool members, int failures_allowed) {
  return validateOnEach(
      ensemble, static_cast<int>(tracks.size()),
      [&](int i) -> Environment& {
        environment.setTrack(tracks[static_cast<size_t>(i)]);
        return environment;
      },
      1, 1, members, failures_allowed);
}
// Whether `candidate`, validated after `best`, replaces it as the one to keep (keep_partial as
// TrainingRunConfig's).
bool replacesBest(KeepRule rule, const Validation& candidate, const Validation* best, bool keep_partial = false);
// How many environments a validation may fail and still replace `best` (none: nullptr): a
// Validator may stop after one more.
int failuresAllowed(const Validation* best, bool keep_partial);

struct CheckRecord {
  int episode = 0;
  long total_steps = 0;
  Validation result;
  double wall_seconds = 0.0;
};

// What a checkpoint holds besides the ensemble and the replay.
struct RunState {
  int episode = 0;  // episodes done
  long total_steps = 0;
  long updates = 0;           // member updates, summed over the members
  double wall_seconds = 0.0;  // training time so far, over all resumes
  int first_pass = -1;        // index into checks of the first passed validation
  int best = -1;              // index into checks of the best one
  std::vector<CheckRecord> checks;
  std::string serialize() const;
  // Throws std::invalid_argument on malformed text.
  static RunState parse(const std::string& text);
};

class TrainingRun {
 public:
  // The run directory's files.
  static constexpr const char* kCheckpoint = "run.ckpt";          // full, with replay and run state
  static constexpr const char* kBestActors = "best_actors.ckpt";  // the best validation's actors
  static constexpr const char* kFirstPassActors = "first_pass_actors.ckpt";
  static constexpr const char* kLastActors = "actors.ckpt";  // after the latest chunk: what driving needs
  static constexpr const char* kCurve = "learning_curve.csv";
  // This process's time per part (profileKeyValues), written when run() returns.
  static constexpr const char* kTimeBreakdown = "time_breakdown.txt";

  // Extra learning-curve columns of an episode (after episode,member,steps,return,success),
  // e.g. the laps and ending of a TORCS episode; `header` names them, both comma-led.
  struct CurveColumns {
    std::string header;
    std::function<std::string(const EpisodeRecord&)> values;
  };

  // With resume, loads the directory's checkpoint into `ensemble` and `replay` (throws
  // CheckpointError when it is missing, truncated or made for other shapes) and cuts the CSV
  // files back to the checkpoint's episode; otherwise creates the directory (refusing one that
  // holds a run, unless overwrite).
  TrainingRun(Ensemble& ensemble, CentralReplay& replay, std::vector<Environment*> environments, TrainConfig train,
              TrainingRunConfig config, Validator validator = {}, CurveColumns columns = {});

  // Trains until train.episodes are done, the budget is spent or (stop_on_pass) a validation
  // passed; `on_episode` sees every episode, `on_check` every validation, and `between_rounds`
  // runs between rounds of steps (trainBamddpg's).
  void run(const EpisodeCallback& on_episode = {}, const std::function<void(const CheckRecord&)>& on_check = {},
           const std::function<void()>& between_rounds = {});

  const RunState& state() const { return state_; }
  // The members' updates during the episode `on_episode` is being told about.
  const UpdateTotals& episodeLearning() const { return episode_learning_; }
  bool resumed() const { return resumed_; }
  std::string path(const char* file) const { return config_.directory + "/" + file; }
  // The wall time of the run so far, with the resumed runs' time.
  double elapsed() const;
  // This process's share of it, and where that went.
  double sessionSeconds() const;
  const TrainingProfile& profile() const { return profile_; }
  // profileKeyValues of this process so far.
  std::string timeBreakdown() const;

 private:
  void openLogs();
  void checkpoint();
  // A failed write (disk full) is reported and training goes on.
  void saveActorsOrWarn(const std::string& file);
  void afterChunk(const std::function<void(const CheckRecord&)>& on_check);

  RunDirectoryLock lock_;  // first: taken before any file of the directory is touched
  Ensemble& ensemble_;
  CentralReplay& replay_;
  std::vector<Environment*> environments_;
  TrainConfig train_;
  TrainingRunConfig config_;
  Validator validator_;
  CurveColumns columns_;
  RunState state_;
  UpdateTotals episode_learning_;
  TrainingProfile profile_;
  bool resumed_ = false;
  double wall_offset_ = 0.0;
  std::chrono::steady_clock::time_point start_;
  std::ofstream curve_, checks_;
};

}  // namespace bamddpg
