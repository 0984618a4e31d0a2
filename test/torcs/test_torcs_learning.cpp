// Learning against the real TORCS: a short seeded training with the default settings (each member
// bound to its own race) must give an aggregate that completes a lap of Aalborg. Races in sync
// mode and training are deterministic, so the run is the same on every machine with the same
// instruction set (CMakeLists.txt has the rounds per set) and this cannot flake; a change that
// breaks learning (or changes it) fails here.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "../common/shipped_settings.h"
#include "bamddpg/run/torcs_experiment.h"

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
