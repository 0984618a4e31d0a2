// Learning against the real TORCS: a short seeded training with the default settings (each member
// bound to its own race) must give an aggregate that completes a lap of Aalborg. Races in sync
// mode and training are deterministic, so the run is the same on every machine with the same
// instruction set (CMakeLists.txt has the rounds per set) and this cannot flake; a change that
// breaks learning (or changes it) fails here.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

#include "../common/shipped_settings.h"
#include "../common/udp_peer.h"
#include "bamddpg/envs/torcs/scr_protocol.h"
#include "bamddpg/run/torcs_experiment.h"
#include "bamddpg/run/training_run.h"

using namespace bamddpg;

namespace {
constexpr uint64_t kSeed = BAMDDPG_LEARNING_TEST_SEED;
constexpr int kEpisodes = BAMDDPG_LEARNING_TEST_EPISODES;
constexpr int kEnvs = BAMDDPG_LEARNING_TEST_ENVS;  // config/train_torcs.yaml's envs
}  // namespace

TEST(TorcsLearning, AShortSeededTrainingLapsAalborg) {
  if (kEpisodes == 0) {
    GTEST_SKIP() << "no calibrated round count for the instruction set " << BAMDDPG_LEARNING_TEST_SIMD
                 << " (CMakeLists.txt, test_torcs_learning)";
  }
  TorcsExperimentConfig c = testing_support::shippedTorcsExperiment();
  c.environment.race.race_script = BAMDDPG_TORCS_RACE;
  c.environment.race.driver_dir = BAMDDPG_TORCS_DRIVER_DIR;
  c.environment.race.port = 3131;  // race k on 3131 + 2k, its spare on the next port
  c.ensemble.seed = kSeed;
  c.train.seed = kSeed;
  c.train.episodes = kEpisodes;
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, kTorcsStateSize, kTorcsActionSize, c.ensemble.members, replaySeed(kSeed));
  int lapped_episodes = 0;
  std::ostringstream episodes;  // shown on failure: which episode first differed from a good run
  {
    // As bamddpg_torcs_experiment builds them: member k drives race k.
    std::vector<std::unique_ptr<TorcsEnvironment>> races;
    std::vector<Environment*> environments;
    for (const TorcsEnvironmentConfig& e : trainingRaces(c.environment, kEnvs)) {
      races.push_back(std::make_unique<TorcsEnvironment>(e));
      environments.push_back(races.back().get());
    }
    trainBamddpg(ensemble, replay, environments, c.train, [&](const EpisodeRecord& r) {
      const TorcsEnvironment& race = *races[static_cast<size_t>(r.environment)];
      lapped_episodes += race.laps() > 0 ? 1 : 0;
      episodes << r.episode << ":" << r.member << ":" << r.steps << ":" << r.total_reward << " ";
    });
    ensemble.synchronize();
  }
  TorcsEnvironmentConfig check = lapCheckRace(c.environment, "road/aalborg");
  check.race.port = 3139;
  check.spare_port = 0;
  TorcsEnvironment race(check);
  const PolicyScore lap = evaluatePolicy(ensemble, race, ensemble.size(), 1, 1);
  EXPECT_EQ(lap.successes, 1) << "after " << kEpisodes << " episodes of seed " << kSeed << ": " << lap.average_steps
                              << " steps, " << torcsEpisodeEndName(race.lastEnd())
                              << "\nepisodes (episode:member:steps:return): " << episodes.str();
  EXPECT_GT(lap.total_reward, 100000.0);
  RecordProperty("training_episodes_with_a_lap", lapped_episodes);
  std::printf("episodes (episode:member:steps:return): %s\n", episodes.str().c_str());
}

namespace {

// Twelve episodes of the defaults on three races (ports 3141-3146, spares included) and a lap check
// after them (3151): the episodes (member, steps, return) and the aggregate's check, as text.
std::string trainBriefly() {
  TorcsExperimentConfig c = testing_support::shippedTorcsExperiment();
  c.environment.race.race_script = BAMDDPG_TORCS_RACE;
  c.environment.race.driver_dir = BAMDDPG_TORCS_DRIVER_DIR;
  c.environment.race.port = 3141;
  c.train.episodes = 12;
  c.train.warmup_transitions = 200;
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, kTorcsStateSize, kTorcsActionSize, c.ensemble.members, replaySeed(c.ensemble.seed));
  std::ostringstream run;
  {
    std::vector<std::unique_ptr<TorcsEnvironment>> races;
    std::vector<Environment*> environments;
    for (const TorcsEnvironmentConfig& e : trainingRaces(c.environment, 3)) {
      races.push_back(std::make_unique<TorcsEnvironment>(e));
      environments.push_back(races.back().get());
    }
    trainBamddpg(ensemble, replay, environments, c.train, [&](const EpisodeRecord& r) {
      run << r.episode << ":" << r.member << ":" << r.steps << ":" << r.total_reward << " ";
    });
  }
  TorcsEnvironmentConfig check = lapCheckRace(c.environment, "road/aalborg");
  check.race.port = 3151;
  check.spare_port = 0;
  TorcsEnvironment race(check);
  const Validation v = validateBySuccess(ensemble, race, 1, 1, true);
  run << "check " << v.passed << " " << v.steps << " " << v.total_reward << " " << v.members_passed;
  return run.str();
}

}  // namespace

// Another local process sends SCR(init) with the protocol's id and a guessed one, and commands, to
// every port of a training run every 10 ms (its races, their spares, the lap check): it is never
// identified, and the run learns exactly what it learns alone (training is deterministic).
TEST(TorcsLearning, AnIntruderOnEveryPortChangesNothing) {
  const std::string alone = trainBriefly();
  std::atomic<bool> going{true};
  std::atomic<int> sent{0}, identified{0};
  std::thread intruder([&] {
    bamddpg_test::UdpPeer peer;
    peer.setTimeout(0.005);
    const std::vector<std::string> messages{formatScrInit("SCR", ScrClientConfig{}.track_angles),
                                            formatScrInit("bamddpg-0000000000000000", ScrClientConfig{}.track_angles),
                                            "(accel 1)(brake 0)(gear 1)(steer 1)(clutch 0)(focus 0)(meta 0)"};
    while (going) {
      for (int port = 3141; port <= 3151; ++port) {
        for (const std::string& m : messages) peer.sendTo(port, m);
        sent += 3;
      }
      for (std::string reply = peer.receive(); !reply.empty(); reply = peer.receive()) {
        if (reply.rfind("***identified***", 0) == 0) ++identified;
      }
    }
  });
  std::string intruded;
  try {
    intruded = trainBriefly();
  } catch (const std::exception& e) {
    intruded = std::string("the run failed: ") + e.what();  // the car was taken from us
  }
  going = false;
  intruder.join();
  EXPECT_GT(sent.load(), 1000);
  EXPECT_EQ(identified.load(), 0) << "the intruder was identified";
  EXPECT_EQ(intruded, alone) << "the intruder changed the run";
}
