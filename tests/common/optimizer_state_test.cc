// Saving and restoring the state that training continues from: an Rng's
// stream (common/base/random.h) and Adam's moments (common/nn/adam.h).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "common/base/random.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"

namespace airdrop {
namespace {

bool BitIdentical(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(RngState, ContinuesTheStreamIncludingTheSpareNormal) {
  Rng rng(7, 3);
  rng.Next();
  rng.Normal();  // leaves a spare normal pending
  const RngState state = rng.state();
  ASSERT_TRUE(state.has_spare_normal);
  Rng restored(999);
  ASSERT_TRUE(restored.set_state(state));
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(restored.Normal(), rng.Normal());
    EXPECT_EQ(restored.Next(), rng.Next());
  }
}

TEST(RngState, RejectsTheAllZeroState) {
  Rng rng(5);
  const uint64_t next = Rng(rng).Next();
  EXPECT_FALSE(rng.set_state(RngState{}));
  EXPECT_EQ(rng.Next(), next);
}

// Sets every gradient of `net` from `rng` (a stand-in for Backward).
void RandomGrads(Mlp* net, Rng& rng) {
  for (int i = 0; i < net->num_layers(); ++i) {
    auto& l = net->mutable_layer(i);
    for (Eigen::Index k = 0; k < l.weight_grad.size(); ++k) {
      l.weight_grad.data()[k] = static_cast<float>(rng.Uniform(-1, 1));
    }
    for (Eigen::Index k = 0; k < l.bias_grad.size(); ++k) {
      l.bias_grad.data()[k] = static_cast<float>(rng.Uniform(-1, 1));
    }
  }
}

Mlp SmallNet() {
  Rng init(3);
  return Mlp::Make(3, {8, 5}, Activation::kRelu, 1, Activation::kIdentity, 4, init);
}

TEST(AdamState, RestoredOptimiserContinuesBitForBit) {
  Mlp net = SmallNet();
  Adam adam(net, {1e-2f, 0.9f, 0.999f, 1e-8f});
  Rng grads(11);
  for (int step = 0; step < 10; ++step) {
    RandomGrads(&net, grads);
    adam.Step(&net);
  }
  const model::AdamProto saved = adam.ToProto();
  EXPECT_EQ(saved.steps(), 10);
  Mlp resumed_net = net;
  Adam resumed(resumed_net, adam.options());
  ASSERT_TRUE(resumed.LoadProto(saved, resumed_net).ok());
  Mlp fresh_net = net;  // the control: moments lost
  Adam fresh(fresh_net, adam.options());
  Rng grads_resumed = grads, grads_fresh = grads;
  for (int step = 0; step < 10; ++step) {
    RandomGrads(&net, grads);
    adam.Step(&net);
    RandomGrads(&resumed_net, grads_resumed);
    resumed.Step(&resumed_net);
    RandomGrads(&fresh_net, grads_fresh);
    fresh.Step(&fresh_net);
  }
  EXPECT_TRUE(BitIdentical(resumed_net.FlatParams(), net.FlatParams()));
  EXPECT_FALSE(BitIdentical(fresh_net.FlatParams(), net.FlatParams()));
  EXPECT_EQ(resumed.steps(), 20);
}

TEST(AdamState, LoadingAnotherShapeFailsAndChangesNothing) {
  Mlp net = SmallNet();
  Adam adam(net, {});
  Rng grads(1);
  RandomGrads(&net, grads);
  adam.Step(&net);
  Rng init(4);
  Mlp other = Mlp::Make(3, {8, 6}, Activation::kRelu, 1, Activation::kIdentity, 4, init);
  Adam other_adam(other, {});
  const std::string before = other_adam.ToProto().SerializeAsString();
  const Status s = other_adam.LoadProto(adam.ToProto(), other);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("optimiser layer 1 is 5x8, the network's 6x8"), std::string::npos)
      << s.message();
  EXPECT_EQ(other_adam.ToProto().SerializeAsString(), before);

  model::AdamProto short_moments = adam.ToProto();
  short_moments.mutable_layers(0)->mutable_weight_v()->RemoveLast();
  EXPECT_FALSE(Adam(net, {}).LoadProto(short_moments, net).ok());
  model::AdamProto fewer_layers = adam.ToProto();
  fewer_layers.mutable_layers()->RemoveLast();
  EXPECT_FALSE(Adam(net, {}).LoadProto(fewer_layers, net).ok());
}

}  // namespace
}  // namespace airdrop
