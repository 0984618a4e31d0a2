// Scalar and matrix aliases shared by the core library.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace bamddpg {

// Networks, replay and environments exchange float32: it halves memory traffic and doubles the
// SIMD width against double, and DDPG needs no more precision. Gradient checks use double.
using Scalar = float;
using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
using Index = Eigen::Index;

// One engine type everywhere so that a seed means the same stream on every build.
using Rng = std::mt19937_64;

}  // namespace bamddpg
