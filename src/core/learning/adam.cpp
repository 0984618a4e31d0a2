#include "bamddpg/learning/adam.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bamddpg {

void AdamConfig::validate(const std::string& what) const {
  auto fail = [&](const std::string& field, double value, const std::string& rule) {
    throw std::invalid_argument(what + "." + field + " = " + std::to_string(value) + ": must be " + rule);
  };
  if (!(learning_rate > 0.0)) fail("learning_rate", learning_rate, "> 0");
  if (!(beta1 >= 0.0 && beta1 < 1.0)) fail("beta1", beta1, "in [0, 1)");
  if (!(beta2 >= 0.0 && beta2 < 1.0)) fail("beta2", beta2, "in [0, 1)");
  if (!(epsilon > 0.0)) fail("epsilon", epsilon, "> 0");
  if (!(max_grad_norm >= 0.0)) fail("max_grad_norm", max_grad_norm, ">= 0 (0 disables clipping)");
}

template <typename T>
Adam<T>::Adam(Index size, const AdamConfig& config)
    : config_(config), m_(VectorT::Zero(size)), v_(VectorT::Zero(size)) {
  config_.validate("adam");
}

template <typename T>
void Adam<T>::step(VectorT& params, VectorT& grads) {
  stepWithTarget(params, grads, nullptr, T(0));
}

template <typename T>
void Adam<T>::step(VectorT& params, VectorT& grads, VectorT& target, T tau) {
  if (target.size() != params.size()) throw std::invalid_argument("adam: target and parameters differ in size");
  stepWithTarget(params, grads, &target, tau);
}

template <typename T>
void Adam<T>::stepWithTarget(VectorT& params, VectorT& grads, VectorT* target, T tau) {
  if (config_.max_grad_norm > 0.0) {
    const T norm = grads.norm();
    if (norm > static_cast<T>(config_.max_grad_norm)) grads *= static_cast<T>(config_.max_grad_norm) / norm;
  }
  ++steps_;
  const double correction1 = 1.0 - std::pow(config_.beta1, static_cast<double>(steps_));
  const double correction2 = 1.0 - std::pow(config_.beta2, static_cast<double>(steps_));
  const T b1 = static_cast<T>(config_.beta1);
  const T b2 = static_cast<T>(config_.beta2);
  const T step_size = static_cast<T>(config_.learning_rate / correction1);
  const T inv_sqrt_correction2 = static_cast<T>(1.0 / std::sqrt(correction2));
  const T eps = static_cast<T>(config_.epsilon);
  // A few vectorised statements per chunk, chunks small enough that m, v, g, p (and the target)
  // stay in L1 between the statements: one pass over memory instead of one per statement.
  constexpr Index kChunk = 512;
  for (Index start = 0; start < params.size(); start += kChunk) {
    const Index n = std::min(kChunk, params.size() - start);
    auto g = grads.segment(start, n).array();
    auto m = m_.segment(start, n).array();
    auto v = v_.segment(start, n).array();
    m = b1 * m + (T(1) - b1) * g;
    v = b2 * v + (T(1) - b2) * g.square();
    auto p = params.segment(start, n).array();
    p -= step_size * m / (v.sqrt() * inv_sqrt_correction2 + eps);
    if (target != nullptr) {
      auto t = target->segment(start, n).array();
      t += tau * (p - t);
    }
  }
}

template class Adam<float>;
template class Adam<double>;

}  // namespace bamddpg
