// Ornstein-Uhlenbeck exploration noise, one independent process per action dimension:
// x += theta * (mu - x) * dt + sigma * sqrt(dt) * N(0, 1). A fresh process (x = mu) each episode.
#pragma once

#include <string>
#include <vector>

#include "bamddpg/util/types.h"

namespace bamddpg {

struct OuParams {
  double theta = 0.15;
  double mu = 0.0;
  double sigma = 0.2;
  double dt = 1.0;
  // Throws std::invalid_argument naming `what` when theta, sigma or dt is negative or not finite.
  void validate(const std::string& what) const;
};

class OuNoise {
 public:
  explicit OuNoise(std::vector<OuParams> dimensions);

  void reset();
  // Advances every dimension one step and returns the new values.
  const Vector& sample(Rng& rng);
  const Vector& value() const { return x_; }
  int size() const { return static_cast<int>(params_.size()); }
  const std::vector<OuParams>& params() const { return params_; }

 private:
  std::vector<OuParams> params_;
  Vector x_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace bamddpg
