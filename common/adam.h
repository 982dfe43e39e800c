// Adam optimiser (Kingma & Ba 2015) for an Mlp: keeps first and second
// moment estimates shaped like the network's parameters and applies the
// bias-corrected update from the gradients the last Backward left in it.
// Value type; not thread-safe. Step never allocates.
#pragma once

#include <vector>

#include "common/mlp.h"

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
