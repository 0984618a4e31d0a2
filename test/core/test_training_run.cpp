// The training run on the arm: killed between chunks and resumed, it ends with the actors of a run
// that never stopped, bit for bit, and its learning curve holds every episode exactly once; the
// best validation's actors are kept; a directory holding a run is never silently overwritten; a
// damaged checkpoint is refused.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "../common/shipped_settings.h"
#include "../common/small_ensemble.h"
#include "bamddpg/learning/checkpoint.h"
#include "bamddpg/run/arm_experiment.h"
#include "bamddpg/run/run_lock.h"
#include "bamddpg/run/training_run.h"
#include "bamddpg/util/text_file.h"

using namespace bamddpg;

namespace {

ArmExperimentConfig smallArm() {
  ArmExperimentConfig c = testing_support::shippedArmExperiment();
  c.ensemble.members = 2;
  c.ensemble.threads = 1;
  c.ensemble.member.actor_hidden = {16};
  c.ensemble.member.critic_hidden = {16};
  c.ensemble.member.twin_critics = true;  // the second critic must survive the checkpoint too
  c.ensemble.member.target_noise = 0.1;
  c.train.episodes = 12;
  c.train.warmup_transitions = 64;
  c.task.max_steps = 40;
  c.replay.capacity = 2000;
  return c;
}

const ArmGeometry& armGeometry() {
  static const ArmGeometry geometry = armGeometryFromUrdfFile(BAMDDPG_TEST_ARM_URDF);
  return geometry;
}

// One process's share of a run: builds everything from the settings (as a restarted process
// does), runs until `stop_after` episodes are done (a "kill" at that chunk boundary), and
// returns the actors' parameters.
struct Trained {
  std::vector<Vector> actors;
  long member_updates = 0;  // critic steps, summed over the members
  Index replay_size = 0;
};

Trained trainFor(const std::string& dir, bool resume, int stop_after, Validator scripted = {}, bool keep_checks = false,
                 long step_budget = 0, bool keep_partial = false) {
  ArmExperimentConfig c = smallArm();
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, ensemble.stateSize(), ensemble.actionSize(), c.ensemble.members, replaySeed(1));
  ArmTask arm(armGeometry(), c.task);
  ArmTask check_arm(armGeometry(), c.task);
  TrainingRunConfig rc;
  rc.directory = dir;
  rc.chunk_episodes = 4;
  rc.resume = resume;
  rc.overwrite = !resume;
  rc.keep_every_check = keep_checks;
  rc.step_budget = step_budget;
  rc.keep_partial = keep_partial;
  TrainConfig train = c.train;
  train.episodes = stop_after;
  auto validator = [&](Ensemble& e, int) {
    const PolicyScore score = evaluatePolicy(e, check_arm, e.size(), 1, 3);
    return Validation{score.successes > 0, score.average_steps, score.total_reward};
  };
  TrainingRun run(ensemble, replay, {&arm}, train, rc, scripted ? scripted : Validator(validator));
  run.run();
  Trained out;
  for (int i = 0; i < ensemble.size(); ++i) {
    out.actors.push_back(ensemble.member(i).actor().params());
    out.member_updates += ensemble.member(i).updates();
  }
  out.replay_size = replay.size();
  return out;
}

std::string tempDir(const std::string& name) {
  return ::testing::TempDir() + "bamddpg_run_" + name + "_" + std::to_string(::getpid());
}

// The learning curve's column `name` of every episode.
std::vector<double> curveColumn(const std::string& dir, const std::string& name) {
  std::istringstream in(readTextFile(dir + "/" + TrainingRun::kCurve));
  std::string line, cell;
  std::getline(in, line);
  std::istringstream header(line);
  int column = -1;
  for (int k = 0; std::getline(header, cell, ','); ++k) {
    if (cell == name) column = k;
  }
  EXPECT_GE(column, 0) << "no column " << name;
  std::vector<double> values;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (int k = 0; std::getline(row, cell, ','); ++k) {
      if (k == column) values.push_back(std::stod(cell));
    }
  }
  return values;
}

std::vector<int> curveEpisodes(const std::string& dir) {
  std::istringstream in(readTextFile(dir + "/" + TrainingRun::kCurve));
  std::string line;
  std::getline(in, line);  // header
  std::vector<int> episodes;
  while (std::getline(in, line)) episodes.push_back(std::stoi(line.substr(0, line.find(','))));
  return episodes;
}

}  // namespace

TEST(TrainingRun, AResumedRunEndsWithTheActorsOfAnUninterruptedOne) {
  const std::string whole = tempDir("whole"), parts = tempDir("parts");
  const std::vector<Vector> expected = trainFor(whole, false, 12).actors;
  trainFor(parts, false, 4);
  trainFor(parts, true, 8);
  const std::vector<Vector> resumed = trainFor(parts, true, 12).actors;
  ASSERT_EQ(resumed.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(resumed[i], expected[i]) << "member " << i;
  // The curve holds each of the 12 episodes once, as the uninterrupted run's does.
  std::vector<int> all(12);
  for (int e = 0; e < 12; ++e) all[static_cast<size_t>(e)] = e;
  EXPECT_EQ(curveEpisodes(parts), all);
  EXPECT_EQ(curveEpisodes(whole), all);
  // Three validations each, the same ones.
  std::string text;
  ArmExperimentConfig c = smallArm();
  Ensemble probe(c.ensemble);
  CentralReplay replay(c.replay, probe.stateSize(), probe.actionSize(), c.ensemble.members, 1);
  loadCheckpoint(parts + "/" + TrainingRun::kCheckpoint, probe, &replay, &text);
  const RunState state = RunState::parse(text);
  EXPECT_EQ(state.episode, 12);
  ASSERT_EQ(state.checks.size(), 3u);
  EXPECT_EQ(state.checks[2].episode, 12);
}

TEST(TrainingRun, TheCurveCarriesTheLearningMetricsOfEachEpisode) {
  const std::string dir = tempDir("metrics");
  trainFor(dir, false, 4);
  const Trained trained = trainFor(dir, true, 12);
  const std::vector<double> updates = curveColumn(dir, "updates");
  const std::vector<double> replay = curveColumn(dir, "replay_size");
  const std::vector<double> loss = curveColumn(dir, "critic_loss");
  const std::vector<double> actor_q = curveColumn(dir, "actor_q");
  const std::vector<double> noise = curveColumn(dir, "noise_scale");
  ASSERT_EQ(updates.size(), 12u);
  // Across the resume too, the last row counts every update and transition of the run.
  EXPECT_EQ(static_cast<long>(updates.back()), trained.member_updates);
  EXPECT_EQ(static_cast<Index>(replay.back()), trained.replay_size);
  EXPECT_EQ(updates.front(), 0.0) << "the first episode is still in the warm-up";
  EXPECT_EQ(loss.front(), 0.0);
  EXPECT_GT(loss.back(), 0.0);
  EXPECT_NE(actor_q.back(), 0.0);
  EXPECT_DOUBLE_EQ(noise.front(), 1.0);
  EXPECT_NEAR(noise.back(), std::pow(0.99, 11), 1e-9);  // the arm's decay per episode (10 digits)
  for (size_t k = 1; k < updates.size(); ++k) EXPECT_GE(updates[k], updates[k - 1]);
}

TEST(TrainingRun, AStepBudgetEndsTheRunAtTheFirstChunkThatReachesItAcrossAResume) {
  const std::string free_run = tempDir("unbudgeted"), whole = tempDir("budget"), parts = tempDir("budget_parts");
  trainFor(free_run, false, 12);
  const std::vector<double> steps = curveColumn(free_run, "total_steps");
  ASSERT_EQ(steps.size(), 12u);
  // One step past the first chunk's (episodes 0-3): the run ends with the second chunk, not mid-way.
  const long budget = static_cast<long>(steps[3]) + 1;
  trainFor(whole, false, 12, {}, false, budget);
  EXPECT_EQ(curveColumn(whole, "total_steps"), std::vector<double>(steps.begin(), steps.begin() + 8));
  trainFor(parts, false, 4, {}, false, budget);
  trainFor(parts, true, 12, {}, false, budget);
  EXPECT_EQ(curveEpisodes(parts).size(), 8u) << "the budget counts the steps before the resume too";
}

TEST(TrainingRun, EpisodesAfterTheLastCheckpointAreRunAgainAndLoggedOnce) {
  const std::string dir = tempDir("cut");
  trainFor(dir, false, 8);
  // What a kill in the middle of the third chunk leaves: two more episodes and a half line.
  {
    std::ofstream curve(dir + "/" + TrainingRun::kCurve, std::ios::app);
    curve << "8,0,0,40,-3,0,80,1\n9,0,1,40,-2,0,80,1\n10,0,0,4";
  }
  trainFor(dir, true, 12);
  std::vector<int> all(12);
  for (int e = 0; e < 12; ++e) all[static_cast<size_t>(e)] = e;
  EXPECT_EQ(curveEpisodes(dir), all);
}

TEST(TrainingRun, ADirectoryHoldingARunIsNotOverwrittenSilently) {
  const std::string dir = tempDir("taken");
  trainFor(dir, false, 4);
  ArmExperimentConfig c = smallArm();
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, ensemble.stateSize(), ensemble.actionSize(), c.ensemble.members, 1);
  ArmTask arm(armGeometry(), c.task);
  TrainingRunConfig rc;
  rc.directory = dir;
  try {
    TrainingRun run(ensemble, replay, {&arm}, c.train, rc);
    FAIL() << "a run directory was taken over";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("holds a run already"), std::string::npos) << e.what();
  }
}

// One process per run directory: a second one (a resume beside a run still training) is refused
// with the holder's pid and touches none of its files; the lock dies with its holder, SIGKILL
// included.
TEST(TrainingRun, ARunDirectoryInUseIsRefusedNamingItsHolderUntilItIsGone) {
  const std::string dir = tempDir("locked");
  trainFor(dir, false, 4);
  const std::string curve = readTextFile(dir + "/learning_curve.csv");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t holder = ::fork();
  ASSERT_GE(holder, 0);
  if (holder == 0) {
    // Only async-signal-safe calls after fork: lock as RunDirectoryLock does, say so, wait.
    const std::string path = dir + "/" + RunDirectoryLock::kFile;
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd < 0 || ::flock(fd, LOCK_EX) != 0) ::_exit(1);
    char byte = 1;
    if (::write(ready[1], &byte, 1) != 1) ::_exit(1);
    for (;;) ::pause();
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  ::close(ready[0]);
  ::close(ready[1]);
  try {
    trainFor(dir, true, 8);
    ADD_FAILURE() << "a second process trained in a run directory in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is in use by"), std::string::npos) << e.what();
  }
  EXPECT_EQ(readTextFile(dir + "/learning_curve.csv"), curve) << "the refused process wrote into the run";
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
  EXPECT_NO_THROW(trainFor(dir, true, 8)) << "the lock outlived its holder";
  {
    RunDirectoryLock first(dir + "/again");
    try {
      RunDirectoryLock second(dir + "/again");
      ADD_FAILURE() << "two locks on one directory";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("process " + std::to_string(::getpid())), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(RunDirectoryLock(dir + "/again")) << "released when its holder is destroyed";
}

TEST(TrainingRun, AResumeFromADamagedOrMissingCheckpointIsRefusedAndStaleTemporariesGo) {
  const std::string dir = tempDir("damaged");
  trainFor(dir, false, 4);
  const std::string path = dir + "/" + TrainingRun::kCheckpoint;
  const std::string stale = path + ".tmp.99999";
  writeTextFile(stale, "half a checkpoint");
  const std::string bytes = readTextFile(path);
  writeTextFile(path, bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(trainFor(dir, true, 8), CheckpointError);
  writeTextFile(path, bytes);
  trainFor(dir, true, 8);
  EXPECT_FALSE(std::ifstream(stale).good()) << "a killed writer's temporary file was left behind";
  std::remove(path.c_str());
  EXPECT_THROW(trainFor(dir, true, 12), CheckpointError);
}

TEST(TrainingRun, TheFirstTheBestAndOnRequestEveryValidationsActorsAreKept) {
  // Scripted validations: fails, passes in 60 steps, in 50, in 70 (the latest pass: the best by the
  // default keep rule).
  const std::vector<Validation> script{{false, 40, -1}, {true, 60, 5}, {true, 50, 6}, {true, 70, 4}};
  std::vector<std::vector<Vector>> seen;  // the actors at each validation
  size_t next = 0;
  auto scripted = [&](Ensemble& e, int) {
    std::vector<Vector> actors;
    for (int i = 0; i < e.size(); ++i) actors.push_back(e.member(i).actor().params());
    seen.push_back(actors);
    return script.at(next++);
  };
  const std::string dir = tempDir("best");
  trainFor(dir, false, 16, scripted, true);
  ASSERT_EQ(seen.size(), 4u);
  ArmExperimentConfig c = smallArm();
  for (int check = 0; check < 4; ++check) {  // every validated ensemble kept, by its episode
    Ensemble kept(c.ensemble);
    loadCheckpoint(dir + "/checks/actors_" + std::to_string(4 * (check + 1)) + ".ckpt", kept);
    EXPECT_EQ(kept.member(1).actor().params(), seen[static_cast<size_t>(check)][1]) << "check " << check;
  }
  for (const auto& [file, check] :
       {std::make_pair(TrainingRun::kBestActors, 3), std::make_pair(TrainingRun::kFirstPassActors, 1)}) {
    Ensemble kept(c.ensemble);
    loadCheckpoint(dir + "/" + file, kept);
    for (int i = 0; i < kept.size(); ++i)
      EXPECT_EQ(kept.member(i).actor().params(), seen[check][static_cast<size_t>(i)]) << file;
  }
}

TEST(TrainingRun, TheRunStateRoundTripsAndMalformedTextIsRefused) {
  RunState s;
  s.episode = 18;
  s.total_steps = 4321;
  s.wall_seconds = 12.345678901234567;
  s.checks.push_back(CheckRecord{9, 2000, Validation{false, 130, -5.5}, 6.25});
  s.checks.push_back(CheckRecord{18, 4321, Validation{true, 1402, 312345.125, 2, 3, 8, 8}, 12.0});
  s.checks.push_back(CheckRecord{27, 6000, Validation{false, 3100, 9e4, 0, 0, 5, 8}, 18.0});
  s.first_pass = 1;
  s.best = 1;
  const RunState t = RunState::parse(s.serialize());
  EXPECT_EQ(t.serialize(), s.serialize());
  EXPECT_EQ(t.wall_seconds, s.wall_seconds);
  EXPECT_THROW(RunState::parse("episode 3\ntotal_steps"), std::invalid_argument);
  EXPECT_EQ(t.checks[1].result.members_passed, 2);
  EXPECT_EQ(t.checks[1].result.members, 3);
  EXPECT_EQ(t.checks[2].result.environments_passed, 5);
  EXPECT_EQ(t.checks[2].result.environments, 8);
  EXPECT_THROW(RunState::parse(s.serialize() + "check 36 7000 0 10 1 24 0 0 9 8\n"), std::invalid_argument)
      << "more environments passed than were validated";
  EXPECT_THROW(RunState::parse(s.serialize() + "check 1 2"), std::invalid_argument);
  EXPECT_THROW(RunState::parse(s.serialize() + "check 27 5000 1 1400 3e5 20 4 3\n"), std::invalid_argument)
      << "more subpolicies passed than were validated";
  // A run state written before members were validated has six fields a check.
  const RunState old = RunState::parse(
      "episode 9\ntotal_steps 2000\nupdates 0\nwall_seconds 6\nfirst_pass 0\n"
      "best 0\ncheck 9 2000 1 1402 312345 6\n");
  ASSERT_EQ(old.checks.size(), 1u);
  EXPECT_TRUE(old.checks[0].result.passed);
  EXPECT_EQ(old.checks[0].result.members, 0);
  // ... and one written before environments were counted, eight.
  const RunState eight = RunState::parse(
      "episode 9\ntotal_steps 2000\nupdates 0\nwall_seconds 6\nfirst_pass 0\n"
      "best 0\ncheck 9 2000 1 1402 312345 6 2 3\n");
  ASSERT_EQ(eight.checks.size(), 1u);
  EXPECT_EQ(eight.checks[0].result.members_passed, 2);
  EXPECT_EQ(eight.checks[0].result.environments, 0);
  s.best = 5;
  EXPECT_THROW(RunState::parse(s.serialize()), std::invalid_argument);
}

TEST(TrainingRun, EachKeepRulePicksItsValidation) {
  // Validated in this order: a failure, then passes in 60 steps with 1 of 3 subpolicies, in 50
  // steps with 2 of 3, in 70 steps with 2 of 3.
  const std::vector<Validation> checks{
      {false, 40, -1, 0, 0}, {true, 60, 5, 1, 3}, {true, 50, 6, 2, 3}, {true, 70, 4, 2, 3}};
  auto kept = [&](KeepRule rule) {
    int best = -1;
    for (int k = 0; k < static_cast<int>(checks.size()); ++k) {
      if (replacesBest(rule, checks[static_cast<size_t>(k)], best < 0 ? nullptr : &checks[static_cast<size_t>(best)]))
        best = k;
    }
    return best;
  };
  EXPECT_EQ(kept(KeepRule::kFastest), 2);
  EXPECT_EQ(kept(KeepRule::kLatest), 3);
  EXPECT_EQ(kept(KeepRule::kMostMembers), 3) << "of equally many subpolicies passing, the latest";
  const Validation most{true, 90, 1, 3, 3};
  EXPECT_TRUE(replacesBest(KeepRule::kMostMembers, most, &checks[3]));
  EXPECT_FALSE(replacesBest(KeepRule::kMostMembers, checks[1], &most)) << "fewer subpolicies passing";
  EXPECT_FALSE(replacesBest(KeepRule::kLatest, checks[0], &most)) << "a failed validation is never kept";
  for (KeepRule rule : {KeepRule::kFastest, KeepRule::kLatest, KeepRule::kMostMembers}) {
    EXPECT_EQ(keepRuleFromName(keepRuleName(rule)), rule);
  }
  EXPECT_THROW(keepRuleFromName("best"), std::invalid_argument);
}

TEST(TrainingRun, KeepPartialKeepsTheMostEnvironmentsPassedUntilAValidationPassesThemAll) {
  // Of 8 environments, validated in this order: 0, 3, 2, 3 (later), all 8 in 70 steps, 7, all 8 in 60.
  const std::vector<Validation> checks{
      {false, 10, 0, 0, 0, 0, 8}, {false, 30, 0, 0, 0, 3, 8}, {false, 20, 0, 0, 0, 2, 8}, {false, 40, 0, 0, 0, 3, 8},
      {true, 70, 0, 0, 0, 8, 8},  {false, 80, 0, 0, 0, 7, 8}, {true, 60, 0, 0, 0, 8, 8}};
  auto keptAfterEach = [&](bool keep_partial) {
    std::vector<int> kept;
    int best = -1;
    for (int k = 0; k < static_cast<int>(checks.size()); ++k) {
      const Validation* b = best < 0 ? nullptr : &checks[static_cast<size_t>(best)];
      if (replacesBest(KeepRule::kFastest, checks[static_cast<size_t>(k)], b, keep_partial)) best = k;
      kept.push_back(best);
    }
    return kept;
  };
  EXPECT_EQ(keptAfterEach(true), (std::vector<int>{-1, 1, 1, 3, 4, 4, 6}));
  EXPECT_EQ(keptAfterEach(false), (std::vector<int>{-1, -1, -1, -1, 4, 4, 6}));
  // What a validation may fail and still be kept: with nothing kept, any number; against 3 of 8,
  // 5 (it may tie); against a pass, none; without keep_partial, none.
  EXPECT_EQ(failuresAllowed(nullptr, true), std::numeric_limits<int>::max());
  EXPECT_EQ(failuresAllowed(&checks[1], true), 5);
  EXPECT_EQ(failuresAllowed(&checks[4], true), 0);
  EXPECT_EQ(failuresAllowed(nullptr, false), 0);
  EXPECT_EQ(failuresAllowed(&checks[1], false), 0);
}

namespace {
// An environment whose every episode ends after `steps` steps, a success or not whatever the
// policy does; it counts its episodes.
class FixedOutcome : public Environment {
 public:
  FixedOutcome(int steps, bool success) : steps_(steps), success_(success) {}
  int stateSize() const override { return 4; }
  int actionSize() const override { return 2; }
  void reset(uint64_t, Scalar* state) override {
    std::fill(state, state + 4, Scalar(0));
    step_ = 0;
    ++episodes;
  }
  StepResult step(const Scalar*, Scalar* next_state) override {
    std::fill(next_state, next_state + 4, Scalar(0));
    StepResult r;
    r.reward = 1;
    r.terminal = ++step_ == steps_;
    r.success = r.terminal && success_;
    return r;
  }
  int episodes = 0;

 private:
  int steps_, step_ = 0;
  bool success_;
};
}  // namespace

// A lap of each of several tracks: passed only when every one passed, the steps added up, the
// subpolicies judged over all of them, and no drive after the first failure.
TEST(TrainingRun, AValidationOnSeveralEnvironmentsPassesOnlyWhenEveryOnePasses) {
  Ensemble ensemble(bamddpg_test::smallEnsemble(3, 4, 2, 8));
  FixedOutcome short_lap(5, true), long_lap(7, true), crash(3, false);
  std::vector<Environment*> all{&short_lap, &long_lap};
  auto on = [&](int i) -> Environment& { return *all[static_cast<size_t>(i)]; };

  const Validation passed = validateOnEach(ensemble, 2, on, 1, 1, true);
  EXPECT_TRUE(passed.passed);
  EXPECT_EQ(passed.steps, 12.0);
  EXPECT_EQ(passed.total_reward, 12.0);
  EXPECT_EQ(passed.members_passed, 3);
  EXPECT_EQ(passed.members, 3);
  EXPECT_EQ(short_lap.episodes, 4) << "the aggregate and each of the 3 subpolicies";

  all = {&crash, &long_lap};
  const Validation failed = validateOnEach(ensemble, 2, on, 1, 1, true);
  EXPECT_FALSE(failed.passed);
  EXPECT_EQ(failed.steps, 3.0);
  EXPECT_EQ(failed.members, 0) << "subpolicies are judged only when the aggregate passed";
  EXPECT_EQ(long_lap.episodes, 4) << "nothing driven after the first failure";

  const Validation one = validateBySuccess(ensemble, short_lap, 1, 1, false);
  EXPECT_TRUE(one.passed);
  EXPECT_EQ(one.steps, 5.0);
  EXPECT_EQ(one.members, 0);
}

// Allowed failures: the aggregate drives on past a failed environment, and stops at the one
// failure too many; the environments it passed are counted.
TEST(TrainingRun, AValidationAllowedFailuresDrivesOnUntilOneFailureTooMany) {
  Ensemble ensemble(bamddpg_test::smallEnsemble(3, 4, 2, 8));
  FixedOutcome crash(3, false), short_lap(5, true), crash_again(2, false), long_lap(7, true);
  std::vector<Environment*> all{&crash, &short_lap, &crash_again, &long_lap};
  auto on = [&](int i) -> Environment& { return *all[static_cast<size_t>(i)]; };

  const Validation one_allowed = validateOnEach(ensemble, 4, on, 1, 1, true, 1);
  EXPECT_FALSE(one_allowed.passed);
  EXPECT_EQ(one_allowed.environments_passed, 1);
  EXPECT_EQ(one_allowed.environments, 4);
  EXPECT_EQ(one_allowed.steps, 10.0) << "3 + 5 + 2: the drive stops at the second failure";
  EXPECT_EQ(long_lap.episodes, 0);

  const Validation two_allowed = validateOnEach(ensemble, 4, on, 1, 1, true, 2);
  EXPECT_EQ(two_allowed.environments_passed, 2);
  EXPECT_EQ(two_allowed.steps, 17.0);
  EXPECT_EQ(two_allowed.members, 0) << "subpolicies are judged only when the aggregate passed all";

  const Validation none_allowed = validateOnEach(ensemble, 4, on, 1, 1, true);
  EXPECT_EQ(none_allowed.environments_passed, 0);
  EXPECT_EQ(none_allowed.steps, 3.0);
  EXPECT_EQ(short_lap.episodes, 2) << "the one-allowed and the two-allowed validations";
}

// A run with keep_partial: each validation is told what it may fail (given the best so far), and
// best_actors.ckpt holds the validation that passed the most environments until one passes all.
TEST(TrainingRun, AKeepPartialRunKeepsTheMostPassedValidationAndTellsTheValidatorWhatItMayFail) {
  const std::vector<Validation> script{
      {false, 40, -1, 0, 0, 2, 4}, {false, 40, -1, 0, 0, 1, 4}, {false, 50, -1, 0, 0, 3, 4}, {true, 70, 4, 0, 0, 4, 4}};
  std::vector<int> allowed;
  std::vector<std::vector<Vector>> seen;
  size_t next = 0;
  auto scripted = [&](Ensemble& e, int failures_allowed) {
    allowed.push_back(failures_allowed);
    seen.emplace_back();
    for (int i = 0; i < e.size(); ++i) seen.back().push_back(e.member(i).actor().params());
    return script.at(next++);
  };
  const std::string dir = tempDir("partial");
  trainFor(dir, false, 12, scripted, false, 0, true);
  EXPECT_EQ(allowed, (std::vector<int>{std::numeric_limits<int>::max(), 2, 2}));
  ArmExperimentConfig c = smallArm();
  Ensemble kept(c.ensemble);
  loadCheckpoint(dir + "/" + TrainingRun::kBestActors, kept);
  EXPECT_EQ(kept.member(0).actor().params(), seen[2][0]) << "3 of 4 passed, the most";
  EXPECT_FALSE(std::ifstream(dir + "/" + TrainingRun::kFirstPassActors).good()) << "no validation passed all";

  trainFor(dir, true, 16, scripted, false, 0, true);
  EXPECT_EQ(allowed.back(), 1) << "resumed: against the 3 of 4 kept before";
  loadCheckpoint(dir + "/" + TrainingRun::kBestActors, kept);
  EXPECT_EQ(kept.member(0).actor().params(), seen[3][0]) << "the pass replaces the partial one";
  const std::string checks = readTextFile(dir + "/checks.csv");
  EXPECT_NE(checks.find(",environments_passed,environments\n"), std::string::npos);
  EXPECT_NE(checks.find(",3,4\n"), std::string::npos);
}
