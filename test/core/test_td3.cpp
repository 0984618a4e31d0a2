// TD3's additions to a member's update, each against values computed here from the member's own
// networks on a replay of one known record: the clipped double-Q target, the second critic's own
// step, the delayed actor step, and target policy smoothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "member_probe.h"

using namespace bamddpg;
using namespace bamddpg::member_probe;

namespace {

DdpgConfig twinMember() {
  DdpgConfig c = smallMember();
  c.twin_critics = true;
  return c;
}

// Moves the second critic's target away from the first's by `shift` at its output bias, so that
// which of the two target values is smaller is known: shift < 0 makes the twin's the smaller one.
void shiftTwinTarget(DdpgMember& member, float shift) {
  DdpgMember::Net& twin = member.twinCriticTarget();
  twin.params() = member.criticTarget().params();
  twin.bias(twin.params(), twin.shape().numLayers() - 1)(0) += shift;
}

double tdLoss(float q, float y) { return static_cast<double>(q - y) * (q - y); }

}  // namespace

TEST(Td3ClippedDoubleQ, TheTargetTakesTheSmallerOfTheTwoTargetCritics) {
  const Record rec;
  for (const float shift : {-0.7f, 0.7f}) {
    DdpgMember member = memberWithDistinctTargets(twinMember());
    shiftTwinTarget(member, shift);
    const float next_action = actorOutput(member.actorTarget(), rec.s2);
    const float first = criticOutput(member.criticTarget(), rec.s2, next_action);
    const float second = criticOutput(member.twinCriticTarget(), rec.s2, next_action);
    ASSERT_NEAR(second - first, shift, 1e-5f);
    const float y = rec.r + 0.9f * std::min(first, second);
    const float y_first = rec.r + 0.9f * first;  // what a member that ignored its twin would use
    const float q = criticOutput(member.critic(), rec.s, rec.a[0]);
    CentralReplay replay = replayOf(rec, false);
    const UpdateStats stats = member.update(replay.buffer(), replay.sampler(), 0);
    EXPECT_NEAR(stats.critic_loss, tdLoss(q, y), 1e-5 * std::max(1.0, tdLoss(q, y))) << "shift " << shift;
    if (shift < 0) {
      EXPECT_GT(std::abs(tdLoss(q, y) - tdLoss(q, y_first)), 1e-3) << "the test must tell them apart";
    }
  }
}

TEST(Td3ClippedDoubleQ, TheSecondCriticStepsTowardsTheSameTargetAndItsTargetFollowsByTau) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets(twinMember());
  CentralReplay replay = replayOf(rec, true);  // target r alone, whatever the target critics say
  const float before = criticOutput(member.twinCritic(), rec.s, rec.a[0]);
  const Vector twin_target = member.twinCriticTarget().params();
  member.update(replay.buffer(), replay.sampler(), 0);
  const float after = criticOutput(member.twinCritic(), rec.s, rec.a[0]);
  EXPECT_LT(std::abs(after - rec.r), std::abs(before - rec.r));
  const Vector expected = twin_target + 0.2f * (member.twinCritic().params() - twin_target);
  EXPECT_LT((member.twinCriticTarget().params() - expected).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_EQ(member.twinCriticOptimizer().steps(), 1);
}

TEST(Td3ClippedDoubleQ, ANonFiniteTwinLossChangesNoWeight) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets(twinMember());
  member.twinCritic().params()[0] = std::nanf("");
  const Vector critic = member.critic().params();
  const Vector actor = member.actor().params();
  CentralReplay replay = replayOf(rec, false);
  EXPECT_THROW(member.update(replay.buffer(), replay.sampler(), 0), std::runtime_error);
  EXPECT_EQ(member.critic().params(), critic);
  EXPECT_EQ(member.actor().params(), actor);
}

TEST(Td3DelayedPolicy, TheActorStepsOncePerPolicyDelayCriticSteps) {
  const Record rec;
  DdpgConfig config = twinMember();
  config.policy_delay = 2;
  DdpgMember member = memberWithDistinctTargets(config);
  CentralReplay replay = replayOf(rec, false);
  const Vector actor = member.actor().params();
  const Vector actor_target = member.actorTarget().params();
  const Vector critic = member.critic().params();
  member.update(replay.buffer(), replay.sampler(), 0);
  EXPECT_NE(member.critic().params(), critic);
  EXPECT_EQ(member.actor().params(), actor) << "first critic step: the actor waits";
  EXPECT_EQ(member.actorTarget().params(), actor_target);
  member.update(replay.buffer(), replay.sampler(), 0);
  EXPECT_NE(member.actor().params(), actor) << "second critic step: the actor steps";
  EXPECT_NE(member.actorTarget().params(), actor_target);
  EXPECT_EQ(member.actorOptimizer().steps(), 1);
}

TEST(Td3TargetSmoothing, NoiseClippedToZeroLeavesTheTargetAsWithoutNoise) {
  const Record rec;
  DdpgConfig clipped = smallMember();
  clipped.target_noise = 0.3;
  clipped.target_noise_clip = 0.0;
  DdpgMember plain = memberWithDistinctTargets();
  DdpgMember smoothed = memberWithDistinctTargets(clipped);
  CentralReplay replay = replayOf(rec, false);
  EXPECT_EQ(plain.update(replay.buffer(), replay.sampler(), 0).critic_loss,
            smoothed.update(replay.buffer(), replay.sampler(), 0).critic_loss);
}

TEST(Td3TargetSmoothing, TheTargetActionIsTheTargetActorsPlusClippedNoiseInsideTheBounds) {
  const Record rec;
  DdpgConfig config = smallMember();
  config.target_noise = 5.0;  // far beyond the clip: every draw lands on +-clip
  config.target_noise_clip = 0.25;
  DdpgMember member = memberWithDistinctTargets(config);
  const float mu = actorOutput(member.actorTarget(), rec.s2);
  const float q = criticOutput(member.critic(), rec.s, rec.a[0]);
  auto lossFor = [&](float next_action) {
    return tdLoss(q, rec.r + 0.9f * criticOutput(member.criticTarget(), rec.s2, next_action));
  };
  const double up = lossFor(std::min(mu + 0.25f, 1.0f));
  const double down = lossFor(std::max(mu - 0.25f, -1.0f));
  ASSERT_GT(std::abs(up - down), 1e-4) << "the test must tell the two signs apart";
  ASSERT_GT(std::abs(up - lossFor(mu)), 1e-4);
  CentralReplay replay = replayOf(rec, false);
  const double loss = member.update(replay.buffer(), replay.sampler(), 0).critic_loss;
  EXPECT_TRUE(std::abs(loss - up) < 1e-5 * std::max(1.0, up) || std::abs(loss - down) < 1e-5 * std::max(1.0, down))
      << "loss " << loss << ", +clip " << up << ", -clip " << down;
}

TEST(Td3TargetSmoothing, TheNoiseIsDrawnFromTheMembersSeedSoRunsRepeat) {
  const Record rec;
  DdpgConfig config = twinMember();
  config.target_noise = 0.2;
  DdpgMember a = memberWithDistinctTargets(config);
  DdpgMember b = memberWithDistinctTargets(config);
  CentralReplay replay = replayOf(rec, false);
  for (int k = 0; k < 4; ++k) {
    a.update(replay.buffer(), replay.sampler(), 0);
    b.update(replay.buffer(), replay.sampler(), 0);
  }
  EXPECT_EQ(a.critic().params(), b.critic().params());
  EXPECT_EQ(a.twinCritic().params(), b.twinCritic().params());
  EXPECT_EQ(a.actor().params(), b.actor().params());
}

TEST(Td3Config, InvalidSettingsAreRefusedByName) {
  DdpgConfig c = smallMember();
  c.policy_delay = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = smallMember();
  c.target_noise = -0.1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = smallMember();
  c.target_noise_clip = std::nan("");
  try {
    c.validate();
    FAIL() << "a NaN clip was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("target_noise_clip"), std::string::npos) << e.what();
  }
}

TEST(Td3Member, WithoutTwinCriticsTheMemberStartsAsBefore) {
  // The second critic is drawn after the first pair: the actor and critic of a seed do not change.
  DdpgMember plain(smallMember(), 3);
  DdpgMember twin(twinMember(), 3);
  EXPECT_EQ(plain.actor().params(), twin.actor().params());
  EXPECT_EQ(plain.critic().params(), twin.critic().params());
  EXPECT_NE(twin.twinCritic().params(), twin.critic().params());
  EXPECT_EQ(twin.twinCritic().params(), twin.twinCriticTarget().params());
  EXPECT_FALSE(plain.hasTwin());
}
