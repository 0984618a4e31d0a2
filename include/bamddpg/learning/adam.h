// Adam (Kingma and Ba) over a flat parameter vector, as one vectorised pass.
#pragma once

#include <string>

#include "bamddpg/util/types.h"

namespace bamddpg {

struct AdamConfig {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  // Rescales the gradient to this global L2 norm when it is larger; 0 disables clipping.
  double max_grad_norm = 0.0;
  // Throws std::invalid_argument naming `what` and the offending field.
  void validate(const std::string& what) const;
};

template <typename T>
class Adam {
 public:
  using VectorT = Eigen::Matrix<T, Eigen::Dynamic, 1>;

  Adam(Index size, const AdamConfig& config);

  // One step with the bias-corrected moments, the same update as torch.optim.Adam:
  // p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps). `grads` may be rescaled in place
  // by clipping.
  void step(VectorT& params, VectorT& grads);
  // The same step, then target += tau * (params - target) on each chunk while it is in cache
  // (DDPG's soft target update, eq. 6), saving a second pass over the parameters.
  void step(VectorT& params, VectorT& grads, VectorT& target, T tau);

  const AdamConfig& config() const { return config_; }
  long steps() const { return steps_; }
  VectorT& firstMoment() { return m_; }
  VectorT& secondMoment() { return v_; }
  const VectorT& firstMoment() const { return m_; }
  const VectorT& secondMoment() const { return v_; }
  void setSteps(long steps) { steps_ = steps; }

 private:
  void stepWithTarget(VectorT& params, VectorT& grads, VectorT* target, T tau);

  AdamConfig config_;
  VectorT m_;
  VectorT v_;
  long steps_ = 0;
};

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace bamddpg
