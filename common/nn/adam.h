// Adam optimiser (Kingma & Ba 2015) for an Mlp: keeps first and second
// moment estimates shaped like the network's parameters and applies the
// bias-corrected update from the gradients the last Backward left in it.
// ToProto / LoadProto save and restore the moments and the step count
// exactly, so training resumed from a checkpoint continues bit for bit.
// Value type; not thread-safe. Step never allocates.
#pragma once

#include <vector>

#include "common/base/status.h"
#include "common/nn/mlp.h"
#include "common/proto/model.pb.h"

namespace airdrop {

struct AdamOptions {
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
};

class Adam {
 public:
  Adam() = default;
  Adam(const Mlp& net, const AdamOptions& options);

  // theta <- theta - lr * m_hat / (sqrt(v_hat) + eps), using net's gradients.
  void Step(Mlp* net);
  int64_t steps() const { return steps_; }
  const AdamOptions& options() const { return options_; }

  // The moments (column-major, per layer) and the step count. The options
  // are not saved: they come from the configuration.
  model::AdamProto ToProto() const;
  // Restores moments and step count from `proto`. Fails, changing nothing,
  // if the layer count or a moment's shape differs from `net`'s (the network
  // this optimiser steps), a value is not finite, or the step count is
  // negative; the message names the layer.
  Status LoadProto(const model::AdamProto& proto, const Mlp& net);

 private:
  struct Moments {
    Matrix weight_m, weight_v;
    Vector bias_m, bias_v;
  };
  AdamOptions options_;
  std::vector<Moments> moments_;
  int64_t steps_ = 0;
};

}  // namespace airdrop
