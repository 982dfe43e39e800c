// A fully connected network (multi-layer perceptron) on Eigen, as a value
// type: copying an Mlp copies its weights and buffers. Any layer sizes; ReLU,
// tanh or identity per layer; batched forward and backward. Data layout is
// column-major with one sample per column, so a row-major array of
// `batch` states of `dim` floats maps directly onto a (dim x batch) matrix.
//
// Buffers are sized once, for `max_batch` columns, in the constructor:
// Forward and Backward never allocate (tests/common/mlp_alloc_test.cc checks).
//
// Thread-safety: none; an Mlp is used by one thread at a time. Forward keeps
// the activations that the following Backward uses.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "common/base/random.h"
#include "common/base/status.h"
#include "common/proto/model.pb.h"

namespace airdrop {

enum class Activation : uint8_t { kIdentity = 0, kRelu = 1, kTanh = 2 };

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using MatrixMap = Eigen::Map<Matrix>;
using ConstMatrixMap = Eigen::Map<const Matrix>;
// A view of the leading columns of a Matrix (contiguous, column-major).
using ColumnBlock = Eigen::Block<Matrix, Eigen::Dynamic, Eigen::Dynamic, true>;

struct LayerSpec {
  int output_dim = 0;
  Activation activation = Activation::kIdentity;
};

class Mlp {
 public:
  struct Layer {
    Matrix weight;       // output_dim x input_dim
    Vector bias;         // output_dim
    Matrix weight_grad;  // same shape as weight
    Vector bias_grad;
    Activation activation = Activation::kIdentity;
    Matrix output;  // output_dim x max_batch: post-activation values of the last Forward
    Matrix delta;   // output_dim x max_batch: dL/d(pre-activation) in Backward
  };

  Mlp() = default;
  // Weights and biases drawn U(-1/sqrt(fan_in), 1/sqrt(fan_in)) (PyTorch's
  // nn.Linear default), from `rng`.
  Mlp(int input_dim, const std::vector<LayerSpec>& layers, int max_batch, Rng& rng);

  // Convenience: hidden layers with `hidden_activation`, one output layer.
  static Mlp Make(int input_dim, const std::vector<int>& hidden, Activation hidden_activation,
                  int output_dim, Activation output_activation, int max_batch, Rng& rng);

  int input_dim() const { return input_dim_; }
  int output_dim() const {
    return layers_.empty() ? input_dim_ : static_cast<int>(layers_.back().weight.rows());
  }
  int max_batch() const { return max_batch_; }
  int num_layers() const { return static_cast<int>(layers_.size()); }
  const Layer& layer(int i) const { return layers_[static_cast<size_t>(i)]; }
  Layer& mutable_layer(int i) { return layers_[static_cast<size_t>(i)]; }
  int64_t num_params() const;

  // Runs the network on input (input_dim x batch), batch <= max_batch.
  // Returns a view of the output (output_dim x batch), valid until the next
  // Forward. noexcept: sizes are checked by AIRDROP_CHECK (a bug, not input).
  ColumnBlock Forward(const Eigen::Ref<const Matrix>& input) noexcept;

  // Backpropagates dL/d(output) (output_dim x batch, the batch of the last
  // Forward). With `param_grads`, overwrites every layer's weight_grad and
  // bias_grad. With `input_grad`, also computes dL/d(input), returned as a
  // view (input_dim x batch); otherwise the returned view is empty.
  ColumnBlock Backward(const Eigen::Ref<const Matrix>& output_grad, bool param_grads,
                       bool input_grad) noexcept;

  // theta <- tau * other + (1 - tau) * theta (Eq. 32). Shapes must match.
  void SoftUpdateFrom(const Mlp& other, float tau);
  void CopyParamsFrom(const Mlp& other);
  bool SameShape(const Mlp& other) const;

  // Sum of squared parameter gradients; scale all gradients.
  double GradSquaredNorm() const;
  void ScaleGrads(float factor);
  // True if every weight and bias is finite.
  bool AllFinite() const;

  // Flat parameter vector: per layer W row-major, then b (the wire format of
  // idl/airdrop.idl ActorWeights).
  std::vector<float> FlatParams() const;
  std::vector<uint32_t> LayerSizes() const;  // [in, h1, ..., out]
  std::vector<uint8_t> Activations() const;
  // Loads flat parameters; fails, leaving the network unchanged, if the
  // shapes differ from this network's or a value is not finite.
  Status SetFlatParams(const std::vector<uint32_t>& layer_sizes,
                       const std::vector<uint8_t>& activations, const float* params, size_t count);

  model::MlpProto ToProto() const;
  // Builds a network from a proto; fails with a message naming what is wrong.
  static StatusOr<Mlp> FromProto(const model::MlpProto& proto, int max_batch);

 private:
  int input_dim_ = 0;
  int max_batch_ = 0;
  int batch_ = 0;      // columns of the last Forward
  Matrix input_;       // input_dim x max_batch copy of the last input
  Matrix input_grad_;  // input_dim x max_batch
  std::vector<Layer> layers_;
};

const char* ActivationName(Activation a);

}  // namespace airdrop
