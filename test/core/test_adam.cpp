#include <gtest/gtest.h>

#include "bamddpg/learning/adam.h"

using namespace bamddpg;

TEST(Adam, MatchesHandComputedSteps) {
  AdamConfig config;
  config.learning_rate = 0.1;
  Adam<double> adam(2, config);
  Eigen::VectorXd p(2), g(2);
  p << 1.0, -2.0;
  // Step 1: m_hat = g and v_hat = g^2, so each parameter moves by lr against the gradient's sign.
  g << 0.5, -1.0;
  adam.step(p, g);
  EXPECT_NEAR(p[0], 0.9, 1e-8);
  EXPECT_NEAR(p[1], -1.9, 1e-8);
  // Step 2: m = [0.095, 0.01], v = [0.00049975, 0.001999], corrections 0.19 and 0.001999:
  // m_hat = [0.5, 0.0526316], sqrt(v_hat) = [0.5, 1.0].
  g << 0.5, 1.0;
  adam.step(p, g);
  EXPECT_NEAR(p[0], 0.8, 1e-8);
  EXPECT_NEAR(p[1], -1.9 - 0.1 * 0.01 / 0.19, 1e-8);
  EXPECT_EQ(adam.steps(), 2);
}

TEST(Adam, FloatAgreesWithDouble) {
  AdamConfig config;
  config.learning_rate = 1e-3;
  Adam<float> single(1000, config);
  Adam<double> reference(1000, config);
  Eigen::VectorXf p = Eigen::VectorXf::Random(1000);
  Eigen::VectorXd pd = p.cast<double>();
  for (int step = 0; step < 20; ++step) {
    Eigen::VectorXf g = Eigen::VectorXf::Random(1000);
    Eigen::VectorXd gd = g.cast<double>();
    single.step(p, g);
    reference.step(pd, gd);
  }
  EXPECT_LT((p.cast<double>() - pd).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Adam, TheStepWithATargetIsTheStepThenTheSoftUpdate) {
  AdamConfig config;
  config.learning_rate = 1e-2;
  Adam<float> fused(1500, config), plain(1500, config);  // more than two chunks, a partial last one
  Eigen::VectorXf p = Eigen::VectorXf::Random(1500), target = Eigen::VectorXf::Random(1500);
  Eigen::VectorXf p2 = p, target2 = target;
  const float tau = 0.05f;
  for (int step = 0; step < 3; ++step) {
    Eigen::VectorXf g = Eigen::VectorXf::Random(1500), g2 = g;
    fused.step(p, g, target, tau);
    plain.step(p2, g2);
    target2.array() += tau * (p2.array() - target2.array());
  }
  EXPECT_EQ(p, p2);
  EXPECT_LT((target - target2).cwiseAbs().maxCoeff(), 1e-7f);
  Eigen::VectorXf short_target(3), g = Eigen::VectorXf::Zero(1500);
  EXPECT_THROW(fused.step(p, g, short_target, tau), std::invalid_argument);
}

TEST(Adam, ClipsTheGlobalGradientNorm) {
  AdamConfig config;
  config.max_grad_norm = 1.0;
  Adam<double> adam(2, config);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd g(2);
  g << 3.0, 4.0;
  adam.step(p, g);
  EXPECT_NEAR(g.norm(), 1.0, 1e-12);
  EXPECT_NEAR(g[0], 0.6, 1e-12);
}

TEST(Adam, RejectsInvalidSettings) {
  AdamConfig bad;
  bad.learning_rate = 0.0;
  EXPECT_THROW(Adam<float>(3, bad), std::invalid_argument);
  bad = AdamConfig{};
  bad.beta2 = 1.0;
  EXPECT_THROW(Adam<float>(3, bad), std::invalid_argument);
  bad = AdamConfig{};
  bad.max_grad_norm = -1.0;
  EXPECT_THROW(Adam<float>(3, bad), std::invalid_argument);
}
