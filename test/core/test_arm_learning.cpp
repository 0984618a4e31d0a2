// BAMDDPG must learn the arm: the aggregated policy of 3 members, trained for 500 episodes with
// the package's default settings, succeeds in at least 90 of 100 evaluation episodes.
// Seeded and deterministic for a given build; with 5 seeds on the development machine the
// aggregate succeeded in 97-100 of 100 episodes (seeds 1-5), so the bound has a wide margin.
#include <gtest/gtest.h>

#include "../common/shipped_settings.h"
#include "bamddpg/run/arm_experiment.h"

using namespace bamddpg;

TEST(ArmLearning, AggregateOfThreeMembersSucceedsInAtLeast90Of100Episodes) {
  ArmExperimentConfig c = testing_support::shippedArmExperiment();
  c.ensemble.members = 3;
  c.ensemble.seed = 1;
  c.train.seed = 1;
  c.train.episodes = 500;
  const ArmGeometry geometry = armGeometryFromUrdfFile(BAMDDPG_TEST_ARM_URDF);
  ArmTask train_task(geometry, c.task);
  ArmTask eval_task(geometry, c.task);
  Ensemble ensemble(c.ensemble);
  CentralReplay replay(c.replay, ArmTask::kStateSize, ArmTask::kActionSize, 3, replaySeed(1));

  const std::vector<PolicyScore> untrained = evaluatePolicies(ensemble, eval_task, 100, c.eval_seed);
  trainBamddpg(ensemble, replay, {&train_task}, c.train);
  const std::vector<PolicyScore> scores = evaluatePolicies(ensemble, eval_task, 100, c.eval_seed);
  std::cout << scoresMarkdown(scores);

  EXPECT_LT(untrained.back().successes, 10) << "the task must not be solvable without learning";
  EXPECT_GE(scores.back().successes, 90);
  EXPECT_GT(scores.back().average_reward, untrained.back().average_reward + 30.0);
}
