#include "common/adam.h"

#include <cmath>

namespace airdrop {

Adam::Adam(const Mlp& net, const AdamOptions& options) : options_(options) {
  for (int i = 0; i < net.num_layers(); ++i) {
    const auto& l = net.layer(i);
    moments_.push_back({Matrix::Zero(l.weight.rows(), l.weight.cols()),
                        Matrix::Zero(l.weight.rows(), l.weight.cols()),
                        Vector::Zero(l.bias.size()), Vector::Zero(l.bias.size())});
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

}  // namespace airdrop
