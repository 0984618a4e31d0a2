#include <gtest/gtest.h>

#include <cmath>

#include "bamddpg/learning/ou_noise.h"

using namespace bamddpg;

TEST(OuNoise, RevertsToTheMeanWithTheExpectedStationaryStatistics) {
  OuParams p;
  p.theta = 0.15;
  p.mu = 0.5;
  p.sigma = 0.2;
  p.dt = 1.0;
  OuNoise noise({p});
  Rng rng(1);
  const int n = 200000;
  double sum = 0.0, sum_sq = 0.0, lag_sum = 0.0;
  double previous = noise.value()[0];
  for (int i = 0; i < n; ++i) {
    const double x = noise.sample(rng)[0];
    sum += x;
    sum_sq += x * x;
    lag_sum += (x - p.mu) * (previous - p.mu);
    previous = x;
  }
  const double mean = sum / n;
  const double variance = sum_sq / n - mean * mean;
  // Discrete OU: x' - mu = (1 - theta dt)(x - mu) + sigma sqrt(dt) e, so the stationary variance is
  // sigma^2 dt / (1 - (1 - theta dt)^2) and the lag-1 autocorrelation is 1 - theta dt.
  const double a = 1.0 - p.theta * p.dt;
  const double stationary = p.sigma * p.sigma * p.dt / (1.0 - a * a);
  EXPECT_NEAR(mean, p.mu, 0.02);
  EXPECT_NEAR(variance, stationary, 0.05 * stationary);
  EXPECT_NEAR(lag_sum / n / variance, a, 0.02);
}

TEST(OuNoise, FollowsTheDiscreteRecursionPullingBackTowardsMu) {
  // x' = x + theta (mu - x) dt + sigma sqrt(dt) e with e from the same generator: a wrong sign or
  // a missing term in the drift leaves this path at once.
  OuParams p;
  p.theta = 0.5;
  p.mu = -0.3;
  p.sigma = 0.4;
  p.dt = 0.25;
  OuNoise noise({p});
  Rng rng(2), replica(2);
  std::normal_distribution<double> normal(0.0, 1.0);
  double x = p.mu;
  for (int i = 0; i < 50; ++i) {
    x += p.theta * (p.mu - x) * p.dt + p.sigma * std::sqrt(p.dt) * normal(replica);
    ASSERT_NEAR(noise.sample(rng)[0], x, 1e-5) << "step " << i;
  }
}

TEST(OuNoise, WithoutDiffusionItStaysAtMuAndResetReturnsThere) {
  OuParams p;
  p.theta = 0.5;
  p.mu = -0.3;
  p.sigma = 0.0;
  OuNoise noise({p, OuParams{}});
  Rng rng(2);
  for (int i = 0; i < 10; ++i) noise.sample(rng);
  EXPECT_FLOAT_EQ(noise.value()[0], -0.3f);
  EXPECT_EQ(noise.size(), 2);

  OuParams wide = p;
  wide.sigma = 1.0;
  OuNoise moving({wide});
  for (int i = 0; i < 10; ++i) moving.sample(rng);
  EXPECT_NE(moving.value()[0], -0.3f);
  moving.reset();
  EXPECT_FLOAT_EQ(moving.value()[0], -0.3f);
}

TEST(OuNoise, RejectsInvalidParameters) {
  OuParams p;
  p.sigma = -1.0;
  EXPECT_THROW(OuNoise({p}), std::invalid_argument);
  p = OuParams{};
  p.dt = 0.0;
  EXPECT_THROW(OuNoise({p}), std::invalid_argument);
  EXPECT_THROW(OuNoise({}), std::invalid_argument);
}
