// Eq. 4-6 of one DDPG member checked against values computed here from its networks, on
// minibatches of one known record: the critic's target uses the target networks and the terminal
// flag (eq. 4), the actor climbs the critic's gradient at its own action (eq. 5), and both targets
// move by tau towards the updated networks (eq. 6).
#include <gtest/gtest.h>

#include <cmath>

#include "member_probe.h"

using namespace bamddpg;
using namespace bamddpg::member_probe;

TEST(DdpgEquation4, TheTargetIsRPlusGammaTimesTheTargetCriticAtTheTargetActorsAction) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets();
  const float q = criticOutput(member.critic(), rec.s, rec.a[0]);
  const float next_action = actorOutput(member.actorTarget(), rec.s2);
  const float y = rec.r + 0.9f * criticOutput(member.criticTarget(), rec.s2, next_action);
  // What a critic bootstrapping from the online networks would see instead.
  const float y_online = rec.r + 0.9f * criticOutput(member.critic(), rec.s2, actorOutput(member.actor(), rec.s2));
  ASSERT_GT(std::abs(y - y_online), 0.05f) << "the test must tell the two apart";

  CentralReplay replay = replayOf(rec, false);
  const UpdateStats stats = member.update(replay.buffer(), replay.sampler(), 0);
  EXPECT_NEAR(stats.mean_q, q, 1e-6);
  EXPECT_NEAR(stats.critic_loss, (q - y) * (q - y), 1e-5 * std::max(1.0f, (q - y) * (q - y)));
}

TEST(DdpgEquation4, ATerminalTransitionsTargetIsTheRewardAlone) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets();
  const float q = criticOutput(member.critic(), rec.s, rec.a[0]);
  const float bootstrap = 0.9f * criticOutput(member.criticTarget(), rec.s2, actorOutput(member.actorTarget(), rec.s2));
  ASSERT_GT(std::abs(bootstrap), 0.01f) << "the test must tell the two apart";
  CentralReplay replay = replayOf(rec, true);
  const UpdateStats stats = member.update(replay.buffer(), replay.sampler(), 0);
  EXPECT_NEAR(stats.critic_loss, (q - rec.r) * (q - rec.r), 1e-5);
}

// n_step: a record of k rewards bootstraps from its s' with gamma^k; a terminal one still not at all.
TEST(DdpgEquation4, ARecordOfThreeStepsBootstrapsWithGammaCubed) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets();
  const float q = criticOutput(member.critic(), rec.s, rec.a[0]);
  const float next_q = criticOutput(member.criticTarget(), rec.s2, actorOutput(member.actorTarget(), rec.s2));
  const float y = rec.r + 0.729f * next_q;
  ASSERT_GT(std::abs(0.81f * next_q), 0.005f) << "the test must tell gamma^3 from gamma^2 and gamma";
  CentralReplay replay = replayOf(rec, false, 3);
  const UpdateStats stats = member.update(replay.buffer(), replay.sampler(), 0);
  EXPECT_NEAR(stats.critic_loss, (q - y) * (q - y), 1e-5 * std::max(1.0f, (q - y) * (q - y)));

  DdpgMember terminal_member = memberWithDistinctTargets();
  CentralReplay terminal = replayOf(rec, true, 3);
  EXPECT_NEAR(terminal_member.update(terminal.buffer(), terminal.sampler(), 0).critic_loss, (q - rec.r) * (q - rec.r),
              1e-5);
}

TEST(DdpgEquation4, TheCriticStepLowersTheTdErrorOfItsRecord) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets();
  CentralReplay replay = replayOf(rec, true);  // a fixed target r: the loss is then comparable
  const double before = member.update(replay.buffer(), replay.sampler(), 0).critic_loss;
  const double after = member.update(replay.buffer(), replay.sampler(), 0).critic_loss;
  EXPECT_LT(after, before);
}

TEST(DdpgEquation5, TheActorMovesAlongTheUpdatedCriticsGradientAtItsOwnAction) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets();
  const Vector actor_before = member.actor().params();
  CentralReplay replay = replayOf(rec, false);
  member.update(replay.buffer(), replay.sampler(), 0);
  // dJ/dtheta of J = Q(s, mu_theta(s)) with the critic after its step (the actor step follows
  // it), by central differences in double precision over the float networks.
  DdpgMember::Net probe = member.actor();
  int checked = 0;
  for (Index i = 0; i < actor_before.size(); ++i) {
    const float h = 1e-2f;
    probe.params() = actor_before;
    probe.params()[i] += h;
    const double up = criticOutput(member.critic(), rec.s, actorOutput(probe, rec.s));
    probe.params()[i] -= 2 * h;
    const double down = criticOutput(member.critic(), rec.s, actorOutput(probe, rec.s));
    const double gradient = (up - down) / (2 * h);
    if (std::abs(gradient) < 1e-3) continue;  // too flat for its sign to be certain in float
    // Adam's first step moves each parameter by about the learning rate, in the gradient's sign.
    const double moved = member.actor().params()[i] - actor_before[i];
    EXPECT_GT(moved * gradient, 0.0) << "parameter " << i << ": dJ/dtheta " << gradient << ", moved " << moved;
    EXPECT_NEAR(std::abs(moved), 1e-4, 1e-5) << "parameter " << i;
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

// actor_smoothness: the actor climbs J = Q(s, mu(s)) - lambda |mu(s) - mu(s')|^2 instead, its
// gradient reaching the actor through both states.
TEST(DdpgEquation5, ASmoothActorAlsoPullsItsActionsAtSAndAtTheNextStateTogether) {
  const Record rec;
  DdpgConfig config = smallMember();
  config.actor_smoothness = 5.0;
  DdpgMember member = memberWithDistinctTargets(config);
  const Vector actor_before = member.actor().params();
  CentralReplay replay = replayOf(rec, false);
  member.update(replay.buffer(), replay.sampler(), 0);
  DdpgMember::Net probe = member.actor();
  auto objective = [&](bool smooth) {
    const float a = actorOutput(probe, rec.s), gap = a - actorOutput(probe, rec.s2);
    return criticOutput(member.critic(), rec.s, a) - (smooth ? 5.0 * gap * gap : 0.0);
  };
  int checked = 0, told_apart = 0;
  for (Index i = 0; i < actor_before.size(); ++i) {
    const float h = 1e-2f;
    double up[2], down[2];
    for (int smooth = 0; smooth < 2; ++smooth) {
      probe.params() = actor_before;
      probe.params()[i] += h;
      up[smooth] = objective(smooth);
      probe.params()[i] -= 2 * h;
      down[smooth] = objective(smooth);
    }
    const double gradient = (up[1] - down[1]) / (2 * h), q_only = (up[0] - down[0]) / (2 * h);
    if (std::abs(gradient) < 1e-3) continue;
    const double moved = member.actor().params()[i] - actor_before[i];
    EXPECT_GT(moved * gradient, 0.0) << "parameter " << i << ": dJ/dtheta " << gradient << ", moved " << moved;
    told_apart += gradient * q_only < 0.0 ? 1 : 0;
    ++checked;
  }
  EXPECT_GT(checked, 5);
  EXPECT_GT(told_apart, 0) << "no parameter where the smoothness term turns the gradient: the test tells nothing";
}

TEST(DdpgEquation6, BothTargetsMoveByTauTowardsTheUpdatedNetworks) {
  const Record rec;
  DdpgMember member = memberWithDistinctTargets();
  const Vector actor_target = member.actorTarget().params();
  const Vector critic_target = member.criticTarget().params();
  CentralReplay replay = replayOf(rec, false);
  member.update(replay.buffer(), replay.sampler(), 0);
  const Vector actor_expected = actor_target + 0.2f * (member.actor().params() - actor_target);
  const Vector critic_expected = critic_target + 0.2f * (member.critic().params() - critic_target);
  EXPECT_LT((member.actorTarget().params() - actor_expected).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_LT((member.criticTarget().params() - critic_expected).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_GT((member.actorTarget().params() - actor_target).cwiseAbs().maxCoeff(), 1e-6f) << "the target moved";
}
