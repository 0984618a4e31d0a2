// Dense multilayer perceptron with batched forward and backward passes.
//
// Layout: batches are matrices with one sample per column, so every layer is one matrix
// product W * X over contiguous columns. All parameters of a network live in one flat, aligned
// vector (each layer's block padded to a 64-byte boundary): Adam, soft target updates and
// checkpoints then run as single vectorised loops over that vector.
#pragma once

#include <string>
#include <vector>

#include "bamddpg/util/types.h"

namespace bamddpg {

enum class Activation { kRelu, kTanh, kSigmoid, kLinear };

const char* activationName(Activation activation);
// Throws std::invalid_argument naming the value when it is not relu, tanh, sigmoid or linear.
Activation activationFromName(const std::string& name);

struct MlpShape {
  std::vector<int> layer_sizes;                        // input, hidden..., output
  Activation output_activation = Activation::kLinear;  // hidden layers are always ReLU

  int inputSize() const { return layer_sizes.front(); }
  int outputSize() const { return layer_sizes.back(); }
  int numLayers() const { return static_cast<int>(layer_sizes.size()) - 1; }
  // Throws std::invalid_argument, naming `what`, for fewer than two sizes or a size below 1.
  void validate(const std::string& what) const;
  bool operator==(const MlpShape& other) const {
    return layer_sizes == other.layer_sizes && output_activation == other.output_activation;
  }
  bool operator!=(const MlpShape& other) const { return !(*this == other); }
};

template <typename T>
class Mlp {
 public:
  using MatrixT = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using VectorT = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using MatrixMap = Eigen::Map<MatrixT, Eigen::AlignedMax>;
  using ConstMatrixMap = Eigen::Map<const MatrixT, Eigen::AlignedMax>;
  using VectorMap = Eigen::Map<VectorT, Eigen::AlignedMax>;
  using ConstVectorMap = Eigen::Map<const VectorT, Eigen::AlignedMax>;

  // Buffers for one batch size, made once and reused for every pass: no allocation per pass.
  struct Workspace {
    int batch = 0;
    std::vector<MatrixT> activations;  // [0] is the input, written by the caller; [l] after layer l
    std::vector<MatrixT> deltas;       // dLoss/dPreactivation of layer l (index l-1)
    MatrixT output_preactivation;      // the last layer's before its activation
    MatrixT& input() { return activations.front(); }
    const MatrixT& output() const { return activations.back(); }
  };

  explicit Mlp(MlpShape shape);

  const MlpShape& shape() const { return shape_; }
  Index numParams() const { return params_.size(); }
  VectorT& params() { return params_; }
  const VectorT& params() const { return params_; }

  // Fan-in uniform initialisation U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for hidden layers and
  // U(-3e-3, 3e-3) for the last layer (Lillicrap et al.), so initial outputs are near zero.
  void initialize(Rng& rng);

  // Views of layer l (0-based) inside any flat vector with this network's layout
  // (parameters, gradients, optimiser moments).
  MatrixMap weight(VectorT& flat, int layer) const;
  ConstMatrixMap weight(const VectorT& flat, int layer) const;
  VectorMap bias(VectorT& flat, int layer) const;
  ConstVectorMap bias(const VectorT& flat, int layer) const;

  Workspace makeWorkspace(int batch) const;

  // Runs the batch in ws.input() through the network; the result is ws.output().
  void forward(Workspace& ws) const;

  // Backpropagates dLoss/dOutput (output x batch) through the pass last run in `ws`.
  // Writes the parameter gradients into `grads` (overwritten, not accumulated) when it is not
  // null, and dLoss/dInput into `input_grad` when that is not null; skipping either skips its
  // matrix products (the actor step needs only the critic's input gradient).
  // `preactivation_penalty` p adds p * sum(z^2) / batch to the loss, z the last layer's
  // pre-activation: unlike the loss through a saturating output (tanh), it still pulls an output
  // stuck at its bound back.
  void backward(const MatrixT& output_grad, Workspace& ws, VectorT* grads, MatrixT* input_grad,
                T preactivation_penalty = T(0)) const;

 private:
  MlpShape shape_;
  std::vector<Index> weight_offsets_;
  std::vector<Index> bias_offsets_;
  VectorT params_;
};

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace bamddpg
