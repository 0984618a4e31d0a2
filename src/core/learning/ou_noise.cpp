#include "bamddpg/learning/ou_noise.h"

#include <cmath>
#include <stdexcept>

namespace bamddpg {

void OuParams::validate(const std::string& what) const {
  auto check = [&](const char* field, double value, bool ok) {
    if (!ok) throw std::invalid_argument(what + "." + field + " = " + std::to_string(value) + " is invalid");
  };
  check("theta", theta, std::isfinite(theta) && theta >= 0.0);
  check("mu", mu, std::isfinite(mu));
  check("sigma", sigma, std::isfinite(sigma) && sigma >= 0.0);
  check("dt", dt, std::isfinite(dt) && dt > 0.0);
}

OuNoise::OuNoise(std::vector<OuParams> dimensions) : params_(std::move(dimensions)) {
  if (params_.empty()) throw std::invalid_argument("OU noise needs at least one action dimension");
  for (size_t i = 0; i < params_.size(); ++i) params_[i].validate("ou_noise[" + std::to_string(i) + "]");
  x_.resize(static_cast<Index>(params_.size()));
  reset();
}

void OuNoise::reset() {
  for (size_t i = 0; i < params_.size(); ++i) x_[static_cast<Index>(i)] = static_cast<Scalar>(params_[i].mu);
  normal_.reset();
}

const Vector& OuNoise::sample(Rng& rng) {
  for (size_t i = 0; i < params_.size(); ++i) {
    const OuParams& p = params_[i];
    const double x = x_[static_cast<Index>(i)];
    const double next = x + p.theta * (p.mu - x) * p.dt + p.sigma * std::sqrt(p.dt) * normal_(rng);
    x_[static_cast<Index>(i)] = static_cast<Scalar>(next);
  }
  return x_;
}

}  // namespace bamddpg
