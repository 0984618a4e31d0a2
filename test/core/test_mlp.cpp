#include <gtest/gtest.h>

#include <cmath>

#include "bamddpg/learning/mlp.h"

using namespace bamddpg;

namespace {

template <typename T>
using MatrixT = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

// Loss = sum(output .* weights), so dLoss/dOutput = weights.
template <typename T>
double loss(const Mlp<T>& net, typename Mlp<T>::Workspace& ws, const MatrixT<T>& weights) {
  net.forward(ws);
  return static_cast<double>((ws.output().array() * weights.array()).sum());
}

// Largest |analytic - numeric| / max(|analytic|, |numeric|, floor) over all entries.
double worstRelativeError(const Eigen::VectorXd& analytic, const Eigen::VectorXd& numeric, double floor) {
  double worst = 0.0;
  for (Index i = 0; i < analytic.size(); ++i) {
    const double scale = std::max({std::abs(analytic[i]), std::abs(numeric[i]), floor});
    worst = std::max(worst, std::abs(analytic[i] - numeric[i]) / scale);
  }
  return worst;
}

// The flat layouts differ between float and double (blocks are padded to 64 bytes), so copy
// layer by layer.
void copyLayers(const Mlp<float>& from, Mlp<double>& to) {
  for (int l = 0; l < from.shape().numLayers(); ++l) {
    to.weight(to.params(), l) = from.weight(from.params(), l).cast<double>();
    to.bias(to.params(), l) = from.bias(from.params(), l).cast<double>();
  }
}

Eigen::VectorXd layerGradients(const Mlp<float>& net, const Eigen::VectorXf& grads, const Mlp<double>& ref) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(ref.numParams());
  for (int l = 0; l < net.shape().numLayers(); ++l) {
    ref.weight(out, l) = net.weight(grads, l).cast<double>();
    ref.bias(out, l) = net.bias(grads, l).cast<double>();
  }
  return out;
}

MlpShape shapeWith(Activation head) { return MlpShape{{5, 7, 6, 3}, head}; }

// Central differences in double of the double copy of a network with the same weights.
Eigen::VectorXd numericParamGradient(Mlp<double>& net, typename Mlp<double>::Workspace& ws,
                                     const Eigen::MatrixXd& weights) {
  const double eps = 1e-6;
  Eigen::VectorXd numeric = Eigen::VectorXd::Zero(net.numParams());
  for (Index i = 0; i < net.numParams(); ++i) {
    const double saved = net.params()[i];
    net.params()[i] = saved + eps;
    const double up = loss(net, ws, weights);
    net.params()[i] = saved - eps;
    const double down = loss(net, ws, weights);
    net.params()[i] = saved;
    numeric[i] = (up - down) / (2 * eps);
  }
  return numeric;
}

}  // namespace

class MlpGradient : public ::testing::TestWithParam<Activation> {};

TEST_P(MlpGradient, DoubleMatchesCentralDifferences) {
  Rng rng(7);
  Mlp<double> net(shapeWith(GetParam()));
  net.initialize(rng);
  // Larger last-layer weights than the 3e-3 init so every layer contributes visibly.
  net.params() = Eigen::VectorXd::Random(net.numParams()) * 0.5;
  auto ws = net.makeWorkspace(4);
  ws.input() = Eigen::MatrixXd::Random(5, 4);
  const Eigen::MatrixXd weights = Eigen::MatrixXd::Random(3, 4);

  loss(net, ws, weights);
  Eigen::VectorXd grads = Eigen::VectorXd::Zero(net.numParams());
  Eigen::MatrixXd input_grad(5, 4);
  net.backward(weights, ws, &grads, &input_grad);

  const Eigen::VectorXd numeric = numericParamGradient(net, ws, weights);
  EXPECT_LT(worstRelativeError(grads, numeric, 1e-7), 1e-5);

  const double eps = 1e-6;
  Eigen::MatrixXd numeric_input(5, 4);
  const Eigen::MatrixXd input = ws.input();
  for (Index j = 0; j < 4; ++j) {
    for (Index i = 0; i < 5; ++i) {
      ws.input() = input;
      ws.input()(i, j) += eps;
      const double up = loss(net, ws, weights);
      ws.input()(i, j) -= 2 * eps;
      const double down = loss(net, ws, weights);
      numeric_input(i, j) = (up - down) / (2 * eps);
    }
  }
  const Eigen::Map<const Eigen::VectorXd> a(input_grad.data(), input_grad.size());
  const Eigen::Map<const Eigen::VectorXd> n(numeric_input.data(), numeric_input.size());
  EXPECT_LT(worstRelativeError(a, n, 1e-7), 1e-5);
}

TEST_P(MlpGradient, FloatMatchesDoubleCentralDifferencesWithin1e3) {
  Mlp<float> net(shapeWith(GetParam()));
  net.params() = Eigen::VectorXf::Random(net.numParams()) * 0.5f;
  Mlp<double> reference(shapeWith(GetParam()));
  copyLayers(net, reference);

  auto ws = net.makeWorkspace(4);
  ws.input() = Eigen::MatrixXf::Random(5, 4);
  auto ref_ws = reference.makeWorkspace(4);
  ref_ws.input() = ws.input().cast<double>();
  const Eigen::MatrixXf weights = Eigen::MatrixXf::Random(3, 4);

  loss(net, ws, weights);
  Eigen::VectorXf grads = Eigen::VectorXf::Zero(net.numParams());
  net.backward(weights, ws, &grads, nullptr);
  const Eigen::VectorXd numeric = numericParamGradient(reference, ref_ws, weights.cast<double>());
  EXPECT_LT(worstRelativeError(layerGradients(net, grads, reference), numeric, 1e-4), 1e-3);
}

TEST_P(MlpGradient, PreactivationPenaltyMatchesCentralDifferences) {
  Mlp<double> net(shapeWith(GetParam()));
  net.params() = Eigen::VectorXd::Random(net.numParams()) * 2.0;  // large: outputs near saturation
  auto ws = net.makeWorkspace(4);
  ws.input() = Eigen::MatrixXd::Random(5, 4);
  const Eigen::MatrixXd weights = Eigen::MatrixXd::Random(3, 4);
  const double penalty = 0.3;
  // The loss of the test plus penalty * sum(z^2) / batch.
  auto penalised = [&] {
    const double plain = loss(net, ws, weights);
    return plain + penalty * ws.output_preactivation.squaredNorm() / 4.0;
  };
  penalised();
  Eigen::VectorXd grads = Eigen::VectorXd::Zero(net.numParams());
  net.backward(weights, ws, &grads, nullptr, penalty);
  const double eps = 1e-6;
  Eigen::VectorXd numeric = Eigen::VectorXd::Zero(net.numParams());
  for (Index i = 0; i < net.numParams(); ++i) {
    const double saved = net.params()[i];
    net.params()[i] = saved + eps;
    const double up = penalised();
    net.params()[i] = saved - eps;
    const double down = penalised();
    net.params()[i] = saved;
    numeric[i] = (up - down) / (2 * eps);
  }
  EXPECT_LT(worstRelativeError(grads, numeric, 1e-7), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Heads, MlpGradient,
                         ::testing::Values(Activation::kLinear, Activation::kTanh, Activation::kSigmoid,
                                           Activation::kRelu),
                         [](const auto& info) { return std::string(activationName(info.param)); });

TEST(Mlp, ForwardMatchesHandComputedNetwork) {
  // 2 -> 2 (ReLU) -> 1 (tanh), weights chosen so one hidden unit is cut by the ReLU.
  Mlp<double> net(MlpShape{{2, 2, 1}, Activation::kTanh});
  net.weight(net.params(), 0) << 1.0, 2.0, -1.0, -1.0;
  net.bias(net.params(), 0) << 0.5, 0.0;
  net.weight(net.params(), 1) << 0.25, 3.0;
  net.bias(net.params(), 1) << -0.1;
  auto ws = net.makeWorkspace(1);
  ws.input() << 1.0, 0.5;
  net.forward(ws);
  // hidden = relu([1 + 1 + 0.5, -1 - 0.5]) = [2.5, 0]; out = tanh(0.625 - 0.1)
  EXPECT_NEAR(ws.output()(0, 0), std::tanh(0.525), 1e-12);
}

TEST(Mlp, InitialisationUsesFanInBoundsAndSmallLastLayer) {
  Rng rng(3);
  Mlp<float> net(MlpShape{{29, 300, 600, 3}, Activation::kTanh});
  net.initialize(rng);
  EXPECT_LE(net.weight(net.params(), 0).cwiseAbs().maxCoeff(), 1.0f / std::sqrt(29.0f));
  EXPECT_GT(net.weight(net.params(), 0).cwiseAbs().maxCoeff(), 0.9f / std::sqrt(29.0f));
  EXPECT_LE(net.weight(net.params(), 1).cwiseAbs().maxCoeff(), 1.0f / std::sqrt(300.0f));
  EXPECT_LE(net.weight(net.params(), 2).cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_LE(net.bias(net.params(), 2).cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_GT(net.weight(net.params(), 2).cwiseAbs().maxCoeff(), 2.5e-3f);
}

TEST(Mlp, LayerBlocksAreAlignedAndDisjoint) {
  Mlp<float> net(MlpShape{{29, 300, 600, 3}, Activation::kTanh});
  Index covered = 0;
  for (int l = 0; l < 3; ++l) {
    // Blocks start 64 bytes apart inside the buffer; the buffer itself has Eigen's alignment for
    // the instruction set of the build (16 bytes in a portable build, 64 with AVX-512).
    const auto* base = reinterpret_cast<const char*>(net.params().data());
    const auto* w = reinterpret_cast<const char*>(net.weight(net.params(), l).data());
    const auto* b = reinterpret_cast<const char*>(net.bias(net.params(), l).data());
    EXPECT_EQ((w - base) % 64, 0);
    EXPECT_EQ((b - base) % 64, 0);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(w) % EIGEN_MAX_ALIGN_BYTES, 0u);
    EXPECT_EQ(reinterpret_cast<uintptr_t>(b) % EIGEN_MAX_ALIGN_BYTES, 0u);
    covered += net.weight(net.params(), l).size() + net.bias(net.params(), l).size();
  }
  EXPECT_EQ(covered, 29 * 300 + 300 + 300 * 600 + 600 + 600 * 3 + 3);
  EXPECT_GE(net.numParams(), covered);
}

TEST(Mlp, RejectsInvalidShapes) {
  EXPECT_THROW(Mlp<float>(MlpShape{{4}, Activation::kLinear}), std::invalid_argument);
  EXPECT_THROW(Mlp<float>(MlpShape{{4, 0, 2}, Activation::kLinear}), std::invalid_argument);
  Mlp<float> net(MlpShape{{4, 2}, Activation::kLinear});
  EXPECT_THROW(net.makeWorkspace(0), std::invalid_argument);
  EXPECT_THROW(activationFromName("softmax"), std::invalid_argument);
  EXPECT_EQ(activationFromName("sigmoid"), Activation::kSigmoid);
}
