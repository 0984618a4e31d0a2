#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "../common/shipped_settings.h"
#include "../common/small_ensemble.h"
#include "bamddpg/envs/torcs/torcs_task.h"
#include "bamddpg/run/torcs_experiment.h"

using namespace bamddpg;

namespace {
ScrSensors straight(double speed_kmh) {
  ScrSensors s;
  s.speed_x = speed_kmh / kKmhPerMs;
  s.track.fill(100.0);
  s.cur_lap_time = 1.0;
  return s;
}
}  // namespace

TEST(TorcsReward, EquationFourteenAtHandComputedStates) {
  const TorcsRewardConfig c;
  // On the axis, aligned, nothing close ahead: r = v.
  EXPECT_DOUBLE_EQ(torcsReward(straight(100), straight(100), c), 100.0);
  // Edge 30 m ahead: eq. 16 scales by 30 / 50.
  ScrSensors s = straight(100);
  s.track[9] = 30;
  EXPECT_NEAR(torcsReward(s, s, c), 60.0, 1e-12);
  // A turn (edge 8 m ahead) at 90.5 km/h: 90.5 * (181 - 90.5) / 120 * 8 / 50.
  s = straight(90.5);
  s.track[9] = 8;
  EXPECT_NEAR(torcsReward(s, s, c), 90.5 * 90.5 / 120.0 * 0.16, 1e-9);
  // Heading 0.3 rad off and halfway to the edge: x cos(0.3) (1 - sin(0.3)) x 0.5.
  s = straight(100);
  s.angle = 0.3;
  s.track_pos = 0.5;
  EXPECT_NEAR(torcsReward(s, s, c), 100.0 * std::cos(0.3) * (1.0 - std::sin(0.3)) * 0.5, 1e-9);
  // Off the track the (1 - |d2|) factor turns the reward negative.
  s = straight(50);
  s.track_pos = 1.5;
  EXPECT_LT(torcsReward(s, s, c), 0.0);
}

TEST(TorcsReward, EquationFourteenAtItsCorners) {
  const TorcsRewardConfig c;  // alpha 120, beta 180, turn at d1 <= 10 m, look-ahead 50 m
  ScrSensors s = straight(200);
  // Above beta in a turn, eq. 15 goes negative: 200 (181 - 200) / 120 = -31.667, x 10 / 50.
  s.track[9] = 10.0;  // exactly 10 m: a turn
  EXPECT_NEAR(torcsReward(s, s, c), -6.333333333, 1e-8);
  s.track[9] = 10.5;  // just beyond: no turn, v itself, x 10.5 / 50
  EXPECT_NEAR(torcsReward(s, s, c), 42.0, 1e-9);
  s = straight(100);
  s.track[9] = 10.0;  // 100 (181 - 100) / 120 = 67.5, x 0.2
  EXPECT_NEAR(torcsReward(s, s, c), 13.5, 1e-9);
  s = straight(120);
  s.track[9] = 50.0;  // exactly 50 m: d1 / 50 = 1, the same as farther
  EXPECT_NEAR(torcsReward(s, s, c), 120.0, 1e-9);
  s.track[9] = 49.0;
  EXPECT_NEAR(torcsReward(s, s, c), 117.6, 1e-9);
  s.track[9] = -1.0;  // off track the sensors read -1: |d1| = 1, a turn: 120 x 61 / 120 / 50
  EXPECT_NEAR(torcsReward(s, s, c), 1.22, 1e-9);
}

TEST(TorcsReward, TurnSpeedTermPeaksAt90Point5KmH) {
  const TorcsRewardConfig c;
  auto at = [&](double v) {
    ScrSensors s = straight(v);
    s.track[9] = 5;
    return torcsReward(s, s, c);
  };
  EXPECT_GT(at(90.5), at(90.0));
  EXPECT_GT(at(90.5), at(91.0));
  EXPECT_GT(at(90.5), at(60.0));
  EXPECT_GT(at(90.5), at(150.0));
}

// The progress reward: the speed along the axis, no cap, less the centre penalty.
TEST(TorcsReward, ProgressPaysTheSpeedAlongTheTrackWithoutACap) {
  ScrSensors s;
  s.track.fill(5.0);  // a turn just ahead: eq. 14 would pay the parabola's value and scale it down
  s.speed_x = 200.0 / kKmhPerMs;
  s.angle = 0.3;
  s.track_pos = 0.5;
  TorcsRewardConfig progress;
  progress.kind = TorcsRewardKind::kProgress;
  EXPECT_NEAR(torcsReward(s, s, progress), 200.0 * std::cos(0.3), 1e-9);
  progress.center_penalty = 0.4;
  EXPECT_NEAR(torcsReward(s, s, progress), 200.0 * std::cos(0.3) - 0.4 * 200.0 * 0.5, 1e-9);
  EXPECT_EQ(torcsReward(s, s, TorcsRewardConfig{}), torcsEq14Reward(s, progress));
  EXPECT_EQ(torcsRewardKindFromName(torcsRewardKindName(TorcsRewardKind::kProgress)), TorcsRewardKind::kProgress);
  EXPECT_THROW(torcsRewardKindFromName("speed"), std::invalid_argument);
  progress.center_penalty = -1.0;
  EXPECT_THROW(progress.validate(), std::invalid_argument);
}

// The distance reward: the metres along the track's middle since the last tick, in km/h over the
// nominal 0.02 s tick, whatever the heading or speed reads; a renumbered lap pays nothing.
TEST(TorcsReward, DistancePaysTheTrackCoveredSinceTheLastTick) {
  ScrSensors before = straight(150);
  before.dist_raced = 1000.0;
  ScrSensors after = before;
  after.dist_raced = 1000.5;
  after.angle = 0.4;  // the heading does not matter: the distance is what a lap's time measures
  TorcsRewardConfig distance;
  distance.kind = TorcsRewardKind::kDistance;
  EXPECT_NEAR(torcsReward(before, after, distance), 0.5 * 180.0, 1e-9);
  after.track_pos = -0.5;
  distance.center_penalty = 0.2;
  EXPECT_NEAR(torcsReward(before, after, distance), 90.0 - 0.2 * 150.0 * 0.5, 1e-9);
  distance.center_penalty = 0.0;
  after.dist_raced = 999.8;  // backwards along the track
  EXPECT_NEAR(torcsReward(before, after, distance), -0.2 * 180.0, 1e-9);
  after.dist_raced = 1000.0 + 3608.0;  // a lap's length at once: TORCS renumbered the lap
  EXPECT_EQ(torcsReward(before, after, distance), 0.0);
  EXPECT_EQ(torcsRewardKindFromName(torcsRewardKindName(TorcsRewardKind::kDistance)), TorcsRewardKind::kDistance);
}

// The task pays each tick the distance since the tick before, from the episode's first packet on.
TEST(TorcsTask, TheDistanceRewardSumsTheStepsDistance) {
  TorcsTaskConfig config;
  config.action_repeat = 3;
  config.reward.kind = TorcsRewardKind::kDistance;
  TorcsTask task(config);
  Scalar state[kTorcsStateSize], next[kTorcsStateSize];
  ScrSensors s = straight(100);
  s.dist_raced = 10.0;
  task.begin(s, state);
  for (double raced : {10.4, 11.0, 11.5}) {
    s.dist_raced = raced;
    task.tick(s);
  }
  EXPECT_NEAR(task.finishStep(next).reward, 1.5 * 180.0, 1e-4);
  s.dist_raced = 12.0;
  task.tick(s);
  EXPECT_FALSE(task.tick(s));
  EXPECT_TRUE(task.tick(s));
  EXPECT_NEAR(task.finishStep(next).reward, 0.5 * 180.0, 1e-4) << "the next step starts from the last tick";
}

// NaN anywhere ends the episode, never the run: a first state that is not finite is refused (the
// caller starts another race), a later one cuts the step there as a truncation.
TEST(TorcsTask, SensorsThatAreNotFiniteEndTheEpisodeNotTheRun) {
  TorcsTaskConfig config;
  config.action_repeat = 4;
  TorcsTask task(config);
  Scalar state[kTorcsStateSize], next[kTorcsStateSize];
  ScrSensors bad = straight(100);
  bad.track[3] = std::nan("");
  EXPECT_FALSE(torcsSensorsFinite(bad));
  EXPECT_THROW(task.begin(bad, state), std::invalid_argument);
  task.begin(straight(100), state);
  EXPECT_FALSE(task.tick(straight(100)));
  bad = straight(100);
  bad.speed_x = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(task.tick(bad)) << "the step ends at the broken tick";
  EXPECT_EQ(task.end(), TorcsEpisodeEnd::kBadSensors);
  const StepResult r = task.finishStep(next);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminal);
  EXPECT_TRUE(std::isfinite(r.reward));
  for (float v : next) EXPECT_TRUE(std::isfinite(v));
  EXPECT_STREQ(torcsEpisodeEndName(TorcsEpisodeEnd::kBadSensors), "sensors not finite");
}

TEST(TorcsTask, LimitsWhoseTicksOverflowAnIntAreRefused) {
  TorcsTaskConfig config;
  config.action_repeat = 4;
  config.episode.max_steps = std::numeric_limits<int>::max() / 4;
  EXPECT_NO_THROW(config.validate());
  config.episode.max_steps += 1;
  EXPECT_THROW(config.validate(), std::invalid_argument);
  config.episode.max_steps = 5000;
  config.episode.no_progress_steps = std::numeric_limits<int>::max() / 2;
  EXPECT_THROW(TorcsTask{config}, std::invalid_argument);
}

// However the car learnt, its drives are scored by eq. 14 (and lap times).
TEST(TorcsExperiment, EvaluationsScoreByEquationFourteenWhateverTheTrainingReward) {
  TorcsTaskConfig training = testing_support::shippedTorcsExperiment().environment.task;
  training.reward.kind = TorcsRewardKind::kProgress;
  training.gearbox.upshifts = kCar1Trb1RpmUpshifts;
  EXPECT_EQ(lapCheckTask(training).reward.kind, TorcsRewardKind::kEq14);
  EXPECT_EQ(drivingTask(training, 100).reward.kind, TorcsRewardKind::kEq14);
  EXPECT_EQ(drivingTask(training, 100).gearbox.upshifts, kCar1Trb1RpmUpshifts) << "the gearbox is how the policy acts";
}

TEST(TorcsObservation, ScalesThe29Values) {
  ScrSensors s = straight(150);
  s.angle = M_PI / 2;
  s.track[0] = 200;
  s.track_pos = -0.25;
  s.speed_y = 30 / kKmhPerMs;
  s.wheel_spin_vel = {50, 50, 100, 100};
  s.rpm = 5000;
  float state[kTorcsStateSize];
  torcsObservation(s, state);
  EXPECT_FLOAT_EQ(state[0], 0.5f);
  EXPECT_FLOAT_EQ(state[1], 1.0f);
  EXPECT_FLOAT_EQ(state[2], 0.5f);
  EXPECT_FLOAT_EQ(state[20], -0.25f);
  EXPECT_FLOAT_EQ(state[21], 0.5f);
  EXPECT_FLOAT_EQ(state[22], 0.1f);
  EXPECT_FLOAT_EQ(state[24], 0.5f);
  EXPECT_FLOAT_EQ(state[27], 1.0f);
  EXPECT_FLOAT_EQ(state[28], 0.5f);
}

TEST(TorcsEpisode, EndsOffTrackBackwardsWithoutProgressOrAtTheLimit) {
  TorcsEpisodeConfig config;
  config.max_steps = 300;
  TorcsEpisodeJudge judge(config);
  ScrSensors s = straight(100);
  for (int k = 0; k < 10; ++k) {
    s.dist_raced += 0.5;
    EXPECT_EQ(judge.judge(s), TorcsEpisodeEnd::kRunning);
  }
  s.track_pos = 1.1;
  EXPECT_EQ(judge.judge(s), TorcsEpisodeEnd::kOffTrack);

  judge.reset();
  s = straight(100);
  s.angle = 2.0;
  EXPECT_EQ(judge.judge(s), TorcsEpisodeEnd::kBackwards);

  // Standing still before the start signal is fine; after it, 100 steps without 2 m end it.
  judge.reset();
  s = straight(0);
  s.cur_lap_time = -0.5;
  for (int k = 0; k < 150; ++k) ASSERT_EQ(judge.judge(s), TorcsEpisodeEnd::kRunning) << k;
  s.cur_lap_time = 0.02;
  for (int k = 0; k < 100; ++k) {
    s.dist_raced += 0.015;  // 1.5 m in 100 steps: too little, but only a full window tells
    ASSERT_EQ(judge.judge(s), TorcsEpisodeEnd::kRunning) << k;
  }
  s.dist_raced += 0.015;
  EXPECT_EQ(judge.judge(s), TorcsEpisodeEnd::kNoProgress);

  judge.reset();
  s = straight(100);
  TorcsEpisodeEnd end = TorcsEpisodeEnd::kRunning;
  int steps = 0;
  while (end == TorcsEpisodeEnd::kRunning) {
    s.dist_raced += 0.5;
    end = judge.judge(s);
    ++steps;
  }
  EXPECT_EQ(end, TorcsEpisodeEnd::kStepLimit);
  EXPECT_EQ(steps, 300);
}

TEST(TorcsEpisode, CountsLapsAndEndsOnOneWhenEvaluating) {
  TorcsEpisodeConfig config;
  config.lap_limit = 1;
  TorcsEpisodeJudge judge(config);
  ScrSensors s = straight(100);
  s.dist_raced = 10;
  EXPECT_EQ(judge.judge(s), TorcsEpisodeEnd::kRunning);
  s.last_lap_time = 81.3;
  s.dist_raced = 20;
  EXPECT_EQ(judge.judge(s), TorcsEpisodeEnd::kLapComplete);
  EXPECT_EQ(judge.laps(), 1);
  EXPECT_STREQ(torcsEpisodeEndName(TorcsEpisodeEnd::kLapComplete), "lap complete");
}

TEST(TorcsCommand, MapsActionsAndShiftsAutomatically) {
  // Speeds in m/s, thresholds in km/h.
  EXPECT_EQ(automaticGear(0), 1);
  EXPECT_EQ(automaticGear(60 / kKmhPerMs), 2);
  EXPECT_EQ(automaticGear(115 / kKmhPerMs), 4);
  EXPECT_EQ(automaticGear(175 / kKmhPerMs), 6);
  EXPECT_EQ(automaticGear(48 / kKmhPerMs), 1);
  EXPECT_EQ(automaticGear(52 / kKmhPerMs), 2);
  const float action[3] = {0.5f, 1.0f, -1.0f};
  const ScrCommand c = torcsCommand(action, 90 / kKmhPerMs, {BrakeMapping::kAffine});
  EXPECT_DOUBLE_EQ(c.steer, 0.5);
  EXPECT_DOUBLE_EQ(c.accel, 1.0);
  EXPECT_DOUBLE_EQ(c.brake, 0.0);
  EXPECT_EQ(c.gear, 3);
  const ScrCommand rpm = torcsCommand(action, 90 / kKmhPerMs, {BrakeMapping::kAffine}, {kCar1Trb1RpmUpshifts});
  EXPECT_EQ(rpm.gear, 2) << "car1-trb1 holds second gear to 131 km/h";
  EXPECT_EQ(rpm.gearbox.upshifts, kCar1Trb1RpmUpshifts) << "the held ticks shift alike";
  const ScrCommand held =
      torcsCommand(action, 125 / kKmhPerMs, {BrakeMapping::kAffine}, {kCar1Trb1RpmUpshifts, 10.0}, 3);
  EXPECT_EQ(held.gear, 3) << "third gear holds to 121 km/h with a 10 km/h margin";
  EXPECT_EQ(held.gearbox.downshift_margin, 10.0) << "and the held ticks with it";
  const float centre[3] = {0.0f, 0.0f, 0.0f};
  EXPECT_DOUBLE_EQ(torcsCommand(centre, 0, {BrakeMapping::kAffine}).accel, 0.5);
  // An actor output of 0: half brake as the paper's affine map has it, released as the positive part.
  EXPECT_DOUBLE_EQ(torcsCommand(centre, 0, {BrakeMapping::kAffine}).brake, 0.5);
  EXPECT_DOUBLE_EQ(torcsCommand(centre, 0, {BrakeMapping::kPositivePart}).brake, 0.0);
  const float braking[3] = {0.0f, -1.0f, 0.6f};
  EXPECT_NEAR(torcsCommand(braking, 0, {BrakeMapping::kAffine}).brake, 0.8, 1e-7);
  EXPECT_NEAR(torcsCommand(braking, 0, {BrakeMapping::kPositivePart}).brake, 0.6, 1e-7);
  const float full[3] = {0.0f, -1.0f, 1.0f};
  EXPECT_DOUBLE_EQ(torcsCommand(full, 0, {BrakeMapping::kPositivePart}).brake, 1.0);
  EXPECT_EQ(brakeMappingFromName("positive_part"), BrakeMapping::kPositivePart);
  EXPECT_STREQ(brakeMappingName(BrakeMapping::kAffine), "affine");
  EXPECT_THROW(brakeMappingFromName("linear"), std::invalid_argument);
}

// With observe_previous_action the state ends with the action held in the step before: zeros at
// the episode's start, then what command() was given, the sensors' part unchanged.
TEST(TorcsTask, TheObservationCanEndWithThePreviousAction) {
  TorcsTaskConfig config;
  config.action_repeat = 2;
  EXPECT_EQ(config.stateSize(), kTorcsStateSize);
  config.observe_previous_action = true;
  ASSERT_EQ(config.stateSize(), kTorcsStateSize + kTorcsActionSize);
  TorcsTask task(config);
  std::vector<float> state(config.stateSize(), 9.0f), plain(kTorcsStateSize);
  task.begin(straight(30), state.data());
  torcsObservation(straight(30), plain.data());
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), state.begin()));
  EXPECT_EQ(std::vector<float>(state.begin() + kTorcsStateSize, state.end()), std::vector<float>(3, 0.0f));
  const float action[3] = {0.25f, -0.5f, 0.75f};
  task.command(action);
  task.tick(straight(31));
  ASSERT_TRUE(task.tick(straight(32)));
  task.finishStep(state.data());
  EXPECT_EQ(std::vector<float>(state.begin() + kTorcsStateSize, state.end()), std::vector<float>(action, action + 3));
  task.begin(straight(30), state.data());
  EXPECT_EQ(state.back(), 0.0f) << "a new episode holds nothing yet";
}

TEST(TorcsTask, OneFootPressesOnlyTheLargerPedal) {
  const PedalMapping both{BrakeMapping::kPositivePart, Pedals::kBoth};
  const PedalMapping one_foot{BrakeMapping::kPositivePart, Pedals::kOneFoot};
  const float braking_on_throttle[3] = {0.0f, -0.4f, 0.5f};  // throttle 0.3, brake 0.5
  EXPECT_NEAR(torcsCommand(braking_on_throttle, 0, both).accel, 0.3, 1e-7);
  EXPECT_NEAR(torcsCommand(braking_on_throttle, 0, both).brake, 0.5, 1e-7);
  EXPECT_EQ(torcsCommand(braking_on_throttle, 0, one_foot).accel, 0.0) << "braking lifts the throttle";
  EXPECT_NEAR(torcsCommand(braking_on_throttle, 0, one_foot).brake, 0.5, 1e-7);
  const float throttle_on_brake[3] = {0.0f, 0.2f, 0.5f};  // throttle 0.6, brake 0.5
  EXPECT_NEAR(torcsCommand(throttle_on_brake, 0, one_foot).accel, 0.6, 1e-7);
  EXPECT_EQ(torcsCommand(throttle_on_brake, 0, one_foot).brake, 0.0);
  // A fresh actor's outputs of 0: the throttle at 0.5 wins against the released brake, and a tie keeps it.
  const float centre[3] = {0.0f, 0.0f, 0.0f};
  EXPECT_DOUBLE_EQ(torcsCommand(centre, 0, one_foot).accel, 0.5);
  const float tie[3] = {0.0f, 0.0f, 0.5f};
  EXPECT_DOUBLE_EQ(torcsCommand(tie, 0, one_foot).accel, 0.5);
  EXPECT_EQ(torcsCommand(tie, 0, one_foot).brake, 0.0);
  EXPECT_EQ(pedalsFromName("one_foot"), Pedals::kOneFoot);
  EXPECT_STREQ(pedalsName(Pedals::kBoth), "both");
  EXPECT_THROW(pedalsFromName("left_foot"), std::invalid_argument);
}

TEST(TorcsEpisode, MeasuresProgressFromTheFirstStepBehindTheLine) {
  // distRaced is negative until the car crosses the start line; driving on is progress.
  TorcsEpisodeJudge judge(TorcsEpisodeConfig{});
  ScrSensors s = straight(40);
  s.dist_raced = -25.0;
  for (int k = 0; k < 300; ++k) {
    s.dist_raced += 0.25;  // 12.5 m/s... 0.25 m per 20 ms step
    ASSERT_EQ(judge.judge(s), TorcsEpisodeEnd::kRunning) << k;
  }
}

TEST(TorcsTask, HoldsActionsForTheRepeatAndSumsTheScaledReward) {
  TorcsTaskConfig config;
  config.action_repeat = 3;
  config.reward_scale = 0.01;
  config.episode.max_steps = 2;  // control steps: 6 ticks
  TorcsTask task(config);
  Scalar state[kTorcsStateSize];
  ScrSensors s = straight(100);
  task.begin(s, state);
  EXPECT_FLOAT_EQ(state[21], 100.0f / 300.0f);
  const float action[3] = {0.0f, 1.0f, -1.0f};
  EXPECT_EQ(task.command(action).gear, 3);  // 100 km/h
  for (int tick = 0; tick < 2; ++tick) {
    s.dist_raced += 0.5;
    EXPECT_FALSE(task.tick(s)) << tick;
  }
  s.dist_raced += 0.5;
  s.speed_x = 120.0 / kKmhPerMs;
  EXPECT_TRUE(task.tick(s));
  StepResult r = task.finishStep(state);
  EXPECT_NEAR(r.reward, 0.01 * (100 + 100 + 120), 1e-5);
  EXPECT_FALSE(r.done());
  EXPECT_FLOAT_EQ(state[21], 120.0f / 300.0f);
  // The second step reaches the limit of 2 control steps on its third tick.
  for (int tick = 0; tick < 2; ++tick) EXPECT_FALSE(task.tick(s));
  EXPECT_TRUE(task.tick(s));
  r = task.finishStep(state);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminal);
  EXPECT_EQ(task.end(), TorcsEpisodeEnd::kStepLimit);
}

TEST(TorcsTask, AnEndInsideTheRepeatEndsTheStepThere) {
  TorcsTaskConfig config;
  config.action_repeat = 5;
  TorcsTask task(config);
  Scalar state[kTorcsStateSize];
  ScrSensors s = straight(50);
  task.begin(s, state);
  EXPECT_FALSE(task.tick(s));
  s.track_pos = -1.2;
  EXPECT_TRUE(task.tick(s));
  const StepResult r = task.finishStep(state);
  EXPECT_TRUE(r.terminal);
  EXPECT_EQ(task.end(), TorcsEpisodeEnd::kOffTrack);
  // A race that stops delivering packets cuts the step: truncated, not terminal.
  task.begin(straight(50), state);
  task.cut();
  EXPECT_TRUE(task.finishStep(state).truncated);
  const float bad[3] = {0.0f, NAN, 0.0f};
  EXPECT_THROW(task.command(bad), std::invalid_argument);
  config.action_repeat = 0;
  EXPECT_THROW(TorcsTask{config}, std::invalid_argument);
}

TEST(TorcsExperiment, ThePaperConfigurationDropsThePackagesAdditionsAndNothingElse) {
  const TorcsExperimentConfig ours = testing_support::shippedTorcsExperiment();
  const TorcsExperimentConfig paper = testing_support::shippedTorcsExperiment("paper.yaml");
  EXPECT_GT(ours.ensemble.member.actor_preactivation_penalty, 0.0);
  EXPECT_EQ(paper.ensemble.member.actor_preactivation_penalty, 0.0);
  EXPECT_EQ(ours.environment.task.pedals.brake, BrakeMapping::kPositivePart);
  EXPECT_EQ(ours.environment.task.pedals.pedals, Pedals::kBoth);
  EXPECT_EQ(paper.environment.task.pedals.brake, BrakeMapping::kAffine);
  EXPECT_EQ(paper.environment.task.pedals.pedals, Pedals::kBoth);
  EXPECT_FALSE(paper.environment.task.observe_previous_action);
  EXPECT_EQ(paper.ensemble.member.state_size, kTorcsStateSize);
  EXPECT_EQ(paper.train.gate_keep_probability, 1.0);
  EXPECT_EQ(paper.train.pulse_probability, 0.0);
  EXPECT_TRUE(ours.ensemble.member.twin_critics);
  EXPECT_GT(ours.ensemble.member.target_noise, 0.0);
  EXPECT_GT(ours.ensemble.member.policy_delay, 1);
  EXPECT_FALSE(paper.ensemble.member.twin_critics);
  EXPECT_EQ(paper.ensemble.member.target_noise, 0.0);
  EXPECT_EQ(paper.ensemble.member.policy_delay, 1);
  EXPECT_LT(ours.environment.task.episode.no_progress_steps, ours.environment.task.episode.max_steps);
  EXPECT_EQ(paper.environment.task.episode.no_progress_steps, paper.environment.task.episode.max_steps);
  // The rest is shared.
  EXPECT_EQ(paper.ensemble.members, ours.ensemble.members);
  EXPECT_EQ(paper.ensemble.member.actor_hidden, ours.ensemble.member.actor_hidden);
  EXPECT_EQ(paper.replay.capacity, ours.replay.capacity);
  EXPECT_EQ(paper.replay.subsample_ratio, ours.replay.subsample_ratio);
  EXPECT_EQ(paper.environment.task.action_repeat, ours.environment.task.action_repeat);
  for (size_t d = 0; d < 3; ++d) EXPECT_EQ(paper.train.noise[d].sigma, ours.train.noise[d].sigma);
}

namespace {

// A straight that ends off track `leave_at` m from the start line: each step moves the car 2 m.
class ScriptedStraight : public Environment {
 public:
  explicit ScriptedStraight(double leave_at) : task_(oneTickSteps()), leave_at_(leave_at) {}
  int stateSize() const override { return kTorcsStateSize; }
  int actionSize() const override { return kTorcsActionSize; }
  void reset(uint64_t, Scalar* state) override {
    sensors_ = straight(100);
    sensors_.dist_from_start = 500.0;
    task_.begin(sensors_, state);
  }
  StepResult step(const Scalar*, Scalar* next_state) override {
    sensors_.dist_from_start += 2.0;
    sensors_.dist_raced += 2.0;
    if (sensors_.dist_from_start >= leave_at_) sensors_.track_pos = 1.5;
    task_.tick(sensors_);
    return task_.finishStep(next_state);
  }
  const TorcsTask& task() const { return task_; }

 private:
  static TorcsTaskConfig oneTickSteps() {
    TorcsTaskConfig config;
    config.action_repeat = 1;
    return config;
  }

  TorcsTask task_;
  ScrSensors sensors_;
  double leave_at_;
};

}  // namespace

// Where a drive left the track is in its row of the tables: the turn a policy loses is there to read.
TEST(TorcsExperiment, DriveTablesSayWhereOnTheTrackEachDriveEnded) {
  Ensemble ensemble(bamddpg_test::smallEnsemble(2, kTorcsStateSize, kTorcsActionSize, 8));
  ScriptedStraight env(620.0);
  const std::vector<DriveResult> drives = evaluateDrives(ensemble, {"road/test"}, [&env](const std::string&) {
    return TorcsCar{env, env.task()};
  });
  ASSERT_EQ(drives.size(), 3u);
  for (const DriveResult& r : drives) {
    EXPECT_EQ(r.end, TorcsEpisodeEnd::kOffTrack);
    EXPECT_DOUBLE_EQ(r.end_distance, 620.0);
    EXPECT_EQ(r.steps, 60);
  }
  const std::string table = driveTableMarkdown(drives);
  EXPECT_NE(table.find("| ended | ended at (m) | pass |"), std::string::npos) << table;
  EXPECT_NE(table.find("| road/test | aggregated | 60 | 0 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| off track | 620 | no |"), std::string::npos) << table;
  EXPECT_NE(driveTableJson(drives).find("\"end_distance\": 620,"), std::string::npos);
}
