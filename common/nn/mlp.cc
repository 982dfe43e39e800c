#include "common/nn/mlp.h"

#include <cmath>

namespace airdrop {

const char* ActivationName(Activation a) {
  switch (a) {
    case Activation::kIdentity:
      return "identity";
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
  }
  return "?";
}

Mlp::Mlp(int input_dim, const std::vector<LayerSpec>& layers, int max_batch, Rng& rng)
    : input_dim_(input_dim), max_batch_(max_batch) {
  AIRDROP_CHECK(input_dim >= 1 && max_batch >= 1 && !layers.empty());
  input_ = Matrix::Zero(input_dim, max_batch);
  input_grad_ = Matrix::Zero(input_dim, max_batch);
  int fan_in = input_dim;
  layers_.reserve(layers.size());
  for (const LayerSpec& spec : layers) {
    AIRDROP_CHECK(spec.output_dim >= 1);
    Layer l;
    const float bound = 1.0f / std::sqrt(static_cast<float>(fan_in));
    l.weight.resize(spec.output_dim, fan_in);
    l.bias.resize(spec.output_dim);
    for (Eigen::Index i = 0; i < l.weight.size(); ++i) {
      l.weight.data()[i] = static_cast<float>(rng.Uniform(-bound, bound));
    }
    for (Eigen::Index i = 0; i < l.bias.size(); ++i) {
      l.bias[i] = static_cast<float>(rng.Uniform(-bound, bound));
    }
    l.weight_grad = Matrix::Zero(spec.output_dim, fan_in);
    l.bias_grad = Vector::Zero(spec.output_dim);
    l.activation = spec.activation;
    l.output = Matrix::Zero(spec.output_dim, max_batch);
    l.delta = Matrix::Zero(spec.output_dim, max_batch);
    layers_.push_back(std::move(l));
    fan_in = spec.output_dim;
  }
}

Mlp Mlp::Make(int input_dim, const std::vector<int>& hidden, Activation hidden_activation,
              int output_dim, Activation output_activation, int max_batch, Rng& rng) {
  std::vector<LayerSpec> specs;
  specs.reserve(hidden.size() + 1);
  for (int h : hidden) specs.push_back({h, hidden_activation});
  specs.push_back({output_dim, output_activation});
  return Mlp(input_dim, specs, max_batch, rng);
}

int64_t Mlp::num_params() const {
  int64_t n = 0;
  for (const Layer& l : layers_) n += l.weight.size() + l.bias.size();
  return n;
}

ColumnBlock Mlp::Forward(const Eigen::Ref<const Matrix>& input) noexcept {
  AIRDROP_CHECK(input.rows() == input_dim_ && input.cols() >= 1 && input.cols() <= max_batch_);
  const Eigen::Index batch = input.cols();
  batch_ = static_cast<int>(batch);
  input_.leftCols(batch) = input;
  const Matrix* previous = &input_;
  for (Layer& l : layers_) {
    auto out = l.output.leftCols(batch);
    out.noalias() = l.weight * previous->leftCols(batch);
    out.colwise() += l.bias;
    switch (l.activation) {
      case Activation::kIdentity:
        break;
      case Activation::kRelu:
        out = out.cwiseMax(0.0f);
        break;
      case Activation::kTanh:
        out = out.array().tanh();
        break;
    }
    previous = &l.output;
  }
  return layers_.back().output.leftCols(batch);
}

ColumnBlock Mlp::Backward(const Eigen::Ref<const Matrix>& output_grad, bool param_grads,
                          bool input_grad) noexcept {
  const Eigen::Index batch = batch_;
  AIRDROP_CHECK(batch >= 1 && output_grad.cols() == batch && output_grad.rows() == output_dim());
  const Eigen::Index top = static_cast<Eigen::Index>(layers_.size()) - 1;
  for (Eigen::Index li = top; li >= 0; --li) {
    Layer& l = layers_[static_cast<size_t>(li)];
    auto delta = l.delta.leftCols(batch);
    const auto out = l.output.leftCols(batch);
    // delta = dL/d(pre-activation): upstream gradient times the activation's
    // derivative, expressed through the stored post-activation output.
    if (li == top) {
      delta = output_grad;
    } else {
      const Layer& above = layers_[static_cast<size_t>(li + 1)];
      delta.noalias() = above.weight.transpose() * above.delta.leftCols(batch);
    }
    switch (l.activation) {
      case Activation::kIdentity:
        break;
      case Activation::kRelu:
        delta = (out.array() > 0.0f).select(delta, 0.0f);
        break;
      case Activation::kTanh:
        delta.array() *= 1.0f - out.array().square();
        break;
    }
    if (param_grads) {
      const Matrix& below = li == 0 ? input_ : layers_[static_cast<size_t>(li - 1)].output;
      l.weight_grad.noalias() = delta * below.leftCols(batch).transpose();
      l.bias_grad.noalias() = delta.rowwise().sum();
    }
  }
  if (!input_grad) return input_grad_.leftCols(0);
  auto in_grad = input_grad_.leftCols(batch);
  in_grad.noalias() = layers_.front().weight.transpose() * layers_.front().delta.leftCols(batch);
  return in_grad;
}

void Mlp::SoftUpdateFrom(const Mlp& other, float tau) {
  AIRDROP_CHECK(SameShape(other));
  for (size_t i = 0; i < layers_.size(); ++i) {
    layers_[i].weight = tau * other.layers_[i].weight + (1.0f - tau) * layers_[i].weight;
    layers_[i].bias = tau * other.layers_[i].bias + (1.0f - tau) * layers_[i].bias;
  }
}

void Mlp::CopyParamsFrom(const Mlp& other) {
  AIRDROP_CHECK(SameShape(other));
  for (size_t i = 0; i < layers_.size(); ++i) {
    layers_[i].weight = other.layers_[i].weight;
    layers_[i].bias = other.layers_[i].bias;
  }
}

bool Mlp::SameShape(const Mlp& other) const {
  if (input_dim_ != other.input_dim_ || layers_.size() != other.layers_.size()) return false;
  for (size_t i = 0; i < layers_.size(); ++i) {
    if (layers_[i].weight.rows() != other.layers_[i].weight.rows() ||
        layers_[i].weight.cols() != other.layers_[i].weight.cols() ||
        layers_[i].activation != other.layers_[i].activation) {
      return false;
    }
  }
  return true;
}

double Mlp::GradSquaredNorm() const {
  double s = 0.0;
  for (const Layer& l : layers_) {
    s += static_cast<double>(l.weight_grad.squaredNorm()) +
         static_cast<double>(l.bias_grad.squaredNorm());
  }
  return s;
}

void Mlp::ScaleGrads(float factor) {
  for (Layer& l : layers_) {
    l.weight_grad *= factor;
    l.bias_grad *= factor;
  }
}

bool Mlp::AllFinite() const {
  for (const Layer& l : layers_) {
    if (!l.weight.allFinite() || !l.bias.allFinite()) return false;
  }
  return true;
}

std::vector<float> Mlp::FlatParams() const {
  std::vector<float> flat;
  flat.reserve(static_cast<size_t>(num_params()));
  for (const Layer& l : layers_) {
    for (Eigen::Index r = 0; r < l.weight.rows(); ++r) {
      for (Eigen::Index c = 0; c < l.weight.cols(); ++c) flat.push_back(l.weight(r, c));
    }
    for (Eigen::Index r = 0; r < l.bias.size(); ++r) flat.push_back(l.bias[r]);
  }
  return flat;
}

std::vector<uint32_t> Mlp::LayerSizes() const {
  std::vector<uint32_t> sizes{static_cast<uint32_t>(input_dim_)};
  for (const Layer& l : layers_) sizes.push_back(static_cast<uint32_t>(l.weight.rows()));
  return sizes;
}

std::vector<uint8_t> Mlp::Activations() const {
  std::vector<uint8_t> acts;
  for (const Layer& l : layers_) acts.push_back(static_cast<uint8_t>(l.activation));
  return acts;
}

Status Mlp::SetFlatParams(const std::vector<uint32_t>& layer_sizes,
                          const std::vector<uint8_t>& activations, const float* params,
                          size_t count) {
  const std::vector<uint32_t> mine = LayerSizes();
  if (layer_sizes != mine) {
    auto join = [](const std::vector<uint32_t>& sizes) {
      std::string text;
      for (size_t i = 0; i < sizes.size(); ++i) {
        if (i > 0) text.push_back('x');
        text.append(std::to_string(sizes[i]));
      }
      return text;
    };
    const std::string got = join(layer_sizes), want = join(mine);
    return Status::Error("layer sizes " + got + " do not match the network's " + want);
  }
  if (activations != Activations()) return Status::Error("activations do not match the network's");
  if (count != static_cast<size_t>(num_params())) {
    return Status::Error("parameter count " + std::to_string(count) + " != expected " +
                         std::to_string(num_params()));
  }
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(params[i])) {
      return Status::Error("parameter " + std::to_string(i) + " is not finite");
    }
  }
  size_t k = 0;
  for (Layer& l : layers_) {
    for (Eigen::Index r = 0; r < l.weight.rows(); ++r) {
      for (Eigen::Index c = 0; c < l.weight.cols(); ++c) l.weight(r, c) = params[k++];
    }
    for (Eigen::Index r = 0; r < l.bias.size(); ++r) l.bias[r] = params[k++];
  }
  return Status::Ok();
}

model::MlpProto Mlp::ToProto() const {
  model::MlpProto proto;
  proto.set_input_dim(input_dim_);
  for (const Layer& l : layers_) {
    model::LayerProto* lp = proto.add_layers();
    lp->set_input_dim(static_cast<int>(l.weight.cols()));
    lp->set_output_dim(static_cast<int>(l.weight.rows()));
    lp->set_activation(static_cast<int>(l.activation));
    for (Eigen::Index r = 0; r < l.weight.rows(); ++r) {
      for (Eigen::Index c = 0; c < l.weight.cols(); ++c) lp->add_weights(l.weight(r, c));
    }
    for (Eigen::Index r = 0; r < l.bias.size(); ++r) lp->add_bias(l.bias[r]);
  }
  return proto;
}

StatusOr<Mlp> Mlp::FromProto(const model::MlpProto& proto, int max_batch) {
  if (proto.input_dim() < 1) return Status::Error("network input_dim must be >= 1");
  if (proto.layers_size() < 1) return Status::Error("network has no layers");
  std::vector<LayerSpec> specs;
  int fan_in = proto.input_dim();
  for (int i = 0; i < proto.layers_size(); ++i) {
    const auto& lp = proto.layers(i);
    const std::string where = "layer " + std::to_string(i) + ": ";
    if (lp.input_dim() != fan_in) {
      return Status::Error(where + "input_dim " + std::to_string(lp.input_dim()) +
                           " != " + std::to_string(fan_in));
    }
    if (lp.output_dim() < 1) return Status::Error(where + "output_dim must be >= 1");
    if (lp.activation() < 0 || lp.activation() > 2) {
      return Status::Error(where + "unknown activation " + std::to_string(lp.activation()));
    }
    if (lp.weights_size() != lp.input_dim() * lp.output_dim() ||
        lp.bias_size() != lp.output_dim()) {
      return Status::Error(where + "weight or bias count does not match its shape");
    }
    specs.push_back({lp.output_dim(), static_cast<Activation>(lp.activation())});
    fan_in = lp.output_dim();
  }
  Rng unused(0);
  Mlp net(proto.input_dim(), specs, max_batch, unused);
  for (int i = 0; i < proto.layers_size(); ++i) {
    const auto& lp = proto.layers(i);
    Layer& l = net.layers_[static_cast<size_t>(i)];
    int k = 0;
    for (Eigen::Index r = 0; r < l.weight.rows(); ++r) {
      for (Eigen::Index c = 0; c < l.weight.cols(); ++c) l.weight(r, c) = lp.weights(k++);
    }
    for (Eigen::Index r = 0; r < l.bias.size(); ++r) l.bias[r] = lp.bias(static_cast<int>(r));
  }
  if (!net.AllFinite()) return Status::Error("network parameters are not all finite");
  return net;
}

}  // namespace airdrop
