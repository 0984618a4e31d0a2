#include "bamddpg/learning/mlp.h"

#include <cmath>
#include <stdexcept>

namespace bamddpg {

const char* activationName(Activation activation) {
  switch (activation) {
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
    case Activation::kSigmoid:
      return "sigmoid";
    case Activation::kLinear:
      return "linear";
  }
  return "unknown";
}

Activation activationFromName(const std::string& name) {
  for (Activation a : {Activation::kRelu, Activation::kTanh, Activation::kSigmoid, Activation::kLinear}) {
    if (name == activationName(a)) return a;
  }
  throw std::invalid_argument("unknown activation '" + name + "' (expected relu, tanh, sigmoid or linear)");
}

void MlpShape::validate(const std::string& what) const {
  if (layer_sizes.size() < 2) {
    throw std::invalid_argument(what + ": a network needs at least an input and an output size");
  }
  for (int size : layer_sizes) {
    if (size < 1) throw std::invalid_argument(what + ": layer size " + std::to_string(size) + " is below 1");
  }
}

namespace {

// Each block starts on a 64-byte boundary so Eigen may use aligned loads for every layer.
template <typename T>
Index alignUp(Index n) {
  constexpr Index kElements = 64 / sizeof(T);
  return (n + kElements - 1) / kElements * kElements;
}

template <typename MatrixT>
void applyActivation(Activation activation, MatrixT& x) {
  using T = typename MatrixT::Scalar;
  switch (activation) {
    case Activation::kRelu:
      x = x.cwiseMax(T(0));
      break;
    case Activation::kTanh:
      x = x.array().tanh().matrix();
      break;
    case Activation::kSigmoid:
      x = (T(1) + (-x.array()).exp()).inverse().matrix();
      break;
    case Activation::kLinear:
      break;
  }
}

// delta = grad * f'(z), with f' written in terms of the stored output y = f(z).
template <typename MatrixT>
void activationGradient(Activation activation, const MatrixT& y, const MatrixT& grad, MatrixT& delta) {
  using T = typename MatrixT::Scalar;
  switch (activation) {
    case Activation::kRelu:
      delta = (y.array() > T(0)).select(grad, T(0));
      break;
    case Activation::kTanh:
      delta = (grad.array() * (T(1) - y.array().square())).matrix();
      break;
    case Activation::kSigmoid:
      delta = (grad.array() * y.array() * (T(1) - y.array())).matrix();
      break;
    case Activation::kLinear:
      delta = grad;
      break;
  }
}

}  // namespace

template <typename T>
Mlp<T>::Mlp(MlpShape shape) : shape_(std::move(shape)) {
  shape_.validate("network shape");
  Index offset = 0;
  for (int l = 0; l < shape_.numLayers(); ++l) {
    const Index rows = shape_.layer_sizes[l + 1];
    const Index cols = shape_.layer_sizes[l];
    weight_offsets_.push_back(offset);
    offset += alignUp<T>(rows * cols);
    bias_offsets_.push_back(offset);
    offset += alignUp<T>(rows);
  }
  params_ = VectorT::Zero(offset);
}

template <typename T>
void Mlp<T>::initialize(Rng& rng) {
  params_.setZero();
  for (int l = 0; l < shape_.numLayers(); ++l) {
    const bool last = l + 1 == shape_.numLayers();
    const double bound = last ? 3e-3 : 1.0 / std::sqrt(static_cast<double>(shape_.layer_sizes[l]));
    std::uniform_real_distribution<double> uniform(-bound, bound);
    auto w = weight(params_, l);
    auto b = bias(params_, l);
    for (Index j = 0; j < w.cols(); ++j) {
      for (Index i = 0; i < w.rows(); ++i) w(i, j) = static_cast<T>(uniform(rng));
    }
    for (Index i = 0; i < b.size(); ++i) b(i) = static_cast<T>(uniform(rng));
  }
}

template <typename T>
typename Mlp<T>::MatrixMap Mlp<T>::weight(VectorT& flat, int layer) const {
  return MatrixMap(flat.data() + weight_offsets_[layer], shape_.layer_sizes[layer + 1], shape_.layer_sizes[layer]);
}

template <typename T>
typename Mlp<T>::ConstMatrixMap Mlp<T>::weight(const VectorT& flat, int layer) const {
  return ConstMatrixMap(flat.data() + weight_offsets_[layer], shape_.layer_sizes[layer + 1], shape_.layer_sizes[layer]);
}

template <typename T>
typename Mlp<T>::VectorMap Mlp<T>::bias(VectorT& flat, int layer) const {
  return VectorMap(flat.data() + bias_offsets_[layer], shape_.layer_sizes[layer + 1]);
}

template <typename T>
typename Mlp<T>::ConstVectorMap Mlp<T>::bias(const VectorT& flat, int layer) const {
  return ConstVectorMap(flat.data() + bias_offsets_[layer], shape_.layer_sizes[layer + 1]);
}

template <typename T>
typename Mlp<T>::Workspace Mlp<T>::makeWorkspace(int batch) const {
  if (batch < 1) throw std::invalid_argument("batch size " + std::to_string(batch) + " is below 1");
  Workspace ws;
  ws.batch = batch;
  for (int size : shape_.layer_sizes) ws.activations.push_back(MatrixT::Zero(size, batch));
  for (int l = 0; l < shape_.numLayers(); ++l) ws.deltas.push_back(MatrixT::Zero(shape_.layer_sizes[l + 1], batch));
  ws.output_preactivation = MatrixT::Zero(shape_.layer_sizes.back(), batch);
  return ws;
}

template <typename T>
void Mlp<T>::forward(Workspace& ws) const {
  for (int l = 0; l < shape_.numLayers(); ++l) {
    MatrixT& out = ws.activations[l + 1];
    out.noalias() = weight(params_, l) * ws.activations[l];
    out.colwise() += bias(params_, l);
    const bool last = l + 1 == shape_.numLayers();
    if (last) ws.output_preactivation = out;
    applyActivation(last ? shape_.output_activation : Activation::kRelu, out);
  }
}

template <typename T>
void Mlp<T>::backward(const MatrixT& output_grad, Workspace& ws, VectorT* grads, MatrixT* input_grad,
                      T preactivation_penalty) const {
  const int layers = shape_.numLayers();
  activationGradient(shape_.output_activation, ws.activations[layers], output_grad, ws.deltas[layers - 1]);
  if (preactivation_penalty != T(0)) {
    ws.deltas[layers - 1] += (T(2) * preactivation_penalty / static_cast<T>(ws.batch)) * ws.output_preactivation;
  }
  for (int l = layers - 1; l >= 0; --l) {
    const MatrixT& delta = ws.deltas[l];
    if (grads != nullptr) {
      weight(*grads, l).noalias() = delta * ws.activations[l].transpose();
      bias(*grads, l).noalias() = delta.rowwise().sum();
    }
    if (l > 0) {
      MatrixT& below = ws.deltas[l - 1];
      below.noalias() = weight(params_, l).transpose() * delta;
      activationGradient(Activation::kRelu, ws.activations[l], below, below);
    } else if (input_grad != nullptr) {
      input_grad->noalias() = weight(params_, 0).transpose() * delta;
    }
  }
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace bamddpg
