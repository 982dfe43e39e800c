#include "common/nn/adam.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace airdrop {

Adam::Adam(const Mlp& net, const AdamOptions& options) : options_(options) {
  for (int i = 0; i < net.num_layers(); ++i) {
    const auto& l = net.layer(i);
    moments_.push_back({Matrix::Zero(l.weight.rows(), l.weight.cols()),
                        Matrix::Zero(l.weight.rows(), l.weight.cols()), Vector::Zero(l.bias.size()),
                        Vector::Zero(l.bias.size())});
  }
}

void Adam::Step(Mlp* net) {
  AIRDROP_CHECK(net->num_layers() == static_cast<int>(moments_.size()));
  ++steps_;
  const float b1 = options_.beta1, b2 = options_.beta2;
  const float correction1 = 1.0f - static_cast<float>(std::pow(b1, static_cast<double>(steps_)));
  const float correction2 = 1.0f - static_cast<float>(std::pow(b2, static_cast<double>(steps_)));
  // Folding the bias corrections into the step size and epsilon is the
  // formulation of the paper's Algorithm 1 (last paragraph of section 2).
  const float step = options_.learning_rate * std::sqrt(correction2) / correction1;
  const float eps = options_.epsilon * std::sqrt(correction2);
  for (int i = 0; i < net->num_layers(); ++i) {
    auto& l = net->mutable_layer(i);
    Moments& m = moments_[static_cast<size_t>(i)];
    m.weight_m = b1 * m.weight_m + (1.0f - b1) * l.weight_grad;
    m.weight_v = b2 * m.weight_v + (1.0f - b2) * l.weight_grad.cwiseAbs2();
    l.weight.array() -= step * m.weight_m.array() / (m.weight_v.array().sqrt() + eps);
    m.bias_m = b1 * m.bias_m + (1.0f - b1) * l.bias_grad;
    m.bias_v = b2 * m.bias_v + (1.0f - b2) * l.bias_grad.cwiseAbs2();
    l.bias.array() -= step * m.bias_m.array() / (m.bias_v.array().sqrt() + eps);
  }
}

namespace {

template <typename Dense>
void CopyOut(const Dense& values, google::protobuf::RepeatedField<float>* out) {
  out->Resize(static_cast<int>(values.size()), 0.0f);
  std::copy(values.data(), values.data() + values.size(), out->mutable_data());
}

// Copies `in` into `values`, which has the expected shape already.
template <typename Dense>
Status CopyIn(const google::protobuf::RepeatedField<float>& in, const std::string& name,
              Dense* values) {
  if (in.size() != values->size()) {
    return Status::Error(name + " has " + std::to_string(in.size()) + " values, expected " +
                         std::to_string(values->size()));
  }
  for (const float v : in) {
    if (!std::isfinite(v)) {
      return Status::Error(name + " holds a non-finite value");
    }
  }
  std::copy(in.begin(), in.end(), values->data());
  return Status::Ok();
}

}  // namespace

model::AdamProto Adam::ToProto() const {
  model::AdamProto proto;
  proto.set_steps(steps_);
  for (const Moments& m : moments_) {
    model::AdamLayerProto* layer = proto.add_layers();
    layer->set_rows(static_cast<int32_t>(m.weight_m.rows()));
    layer->set_cols(static_cast<int32_t>(m.weight_m.cols()));
    CopyOut(m.weight_m, layer->mutable_weight_m());
    CopyOut(m.weight_v, layer->mutable_weight_v());
    CopyOut(m.bias_m, layer->mutable_bias_m());
    CopyOut(m.bias_v, layer->mutable_bias_v());
  }
  return proto;
}

Status Adam::LoadProto(const model::AdamProto& proto, const Mlp& net) {
  if (proto.layers_size() != net.num_layers()) {
    return Status::Error("optimiser state has " + std::to_string(proto.layers_size()) +
                         " layers, the network " + std::to_string(net.num_layers()));
  }
  if (proto.steps() < 0) {
    return Status::Error("optimiser state has a negative step count");
  }
  std::vector<Moments> moments;
  for (int i = 0; i < net.num_layers(); ++i) {
    const auto& l = net.layer(i);
    const model::AdamLayerProto& p = proto.layers(i);
    const std::string name = "optimiser layer " + std::to_string(i);
    if (p.rows() != l.weight.rows() || p.cols() != l.weight.cols()) {
      return Status::Error(name + " is " + std::to_string(p.rows()) + "x" +
                           std::to_string(p.cols()) + ", the network's " +
                           std::to_string(l.weight.rows()) + "x" + std::to_string(l.weight.cols()));
    }
    Moments m{Matrix(l.weight.rows(), l.weight.cols()), Matrix(l.weight.rows(), l.weight.cols()),
              Vector(l.bias.size()), Vector(l.bias.size())};
    AIRDROP_RETURN_IF_ERROR(CopyIn(p.weight_m(), name + " weight_m", &m.weight_m));
    AIRDROP_RETURN_IF_ERROR(CopyIn(p.weight_v(), name + " weight_v", &m.weight_v));
    AIRDROP_RETURN_IF_ERROR(CopyIn(p.bias_m(), name + " bias_m", &m.bias_m));
    AIRDROP_RETURN_IF_ERROR(CopyIn(p.bias_v(), name + " bias_v", &m.bias_v));
    moments.push_back(std::move(m));
  }
  moments_ = std::move(moments);
  steps_ = proto.steps();
  return Status::Ok();
}

}  // namespace airdrop
