#include "common/nn/mlp.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/nn/adam.h"

namespace airdrop {
namespace {

// L = sum_ij c_ij * out_ij in double, for finite differences.
double Loss(Mlp& net, const Matrix& x, const Matrix& c) {
  auto out = net.Forward(x);
  double l = 0;
  for (Eigen::Index j = 0; j < out.cols(); ++j) {
    for (Eigen::Index i = 0; i < out.rows(); ++i) l += static_cast<double>(c(i, j)) * out(i, j);
  }
  return l;
}

void ExpectClose(double analytic, double numeric, const std::string& what) {
  EXPECT_NEAR(analytic, numeric, 3e-3 + 2e-2 * std::abs(numeric)) << what;
}

struct Case {
  std::vector<LayerSpec> layers;
  int input_dim;
  const char* name;
};

class MlpGradient : public ::testing::TestWithParam<int> {};

std::vector<Case> Cases() {
  using A = Activation;
  return {
      {{{1, A::kIdentity}}, 3, "linear 3->1"},
      {{{5, A::kTanh}, {1, A::kTanh}}, 2, "tanh 2->5->1"},
      {{{6, A::kRelu}, {4, A::kRelu}, {1, A::kIdentity}}, 4, "relu 4->6->4->1"},
      {{{7, A::kTanh}, {3, A::kRelu}, {2, A::kIdentity}}, 3, "mixed 3->7->3->2"},
      {{{32, A::kTanh}, {64, A::kTanh}, {1, A::kTanh}}, 2, "actor 2->32->64->1"},
      {{{32, A::kRelu}, {64, A::kRelu}, {64, A::kRelu}, {64, A::kRelu}, {1, A::kIdentity}},
       4,
       "critic 4->32->64->64->64->1"},
  };
}

TEST_P(MlpGradient, MatchesFiniteDifferences) {
  const Case c = Cases()[static_cast<size_t>(GetParam())];
  Rng rng(100 + static_cast<uint64_t>(GetParam()));
  const int batch = 5;
  Mlp net(c.input_dim, c.layers, 8, rng);
  Matrix x(c.input_dim, batch), coef(net.output_dim(), batch);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  for (Eigen::Index i = 0; i < coef.size(); ++i) {
    coef.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  }

  net.Forward(x);
  Matrix in_grad = net.Backward(coef, true, true);
  const float h = 1e-3f;  // small: ReLU kinks must not fall inside [x-h, x+h]
  for (int li = 0; li < net.num_layers(); ++li) {
    Mlp::Layer& l = net.mutable_layer(li);
    Matrix wg = l.weight_grad;
    Vector bg = l.bias_grad;
    for (int k = 0; k < 12; ++k) {
      const Eigen::Index idx =
          static_cast<Eigen::Index>(rng.UniformInt(static_cast<uint64_t>(l.weight.size())));
      const float saved = l.weight.data()[idx];
      l.weight.data()[idx] = saved + h;
      const double up = Loss(net, x, coef);
      l.weight.data()[idx] = saved - h;
      const double down = Loss(net, x, coef);
      l.weight.data()[idx] = saved;
      ExpectClose(
          wg.data()[idx], (up - down) / (2 * h),
          std::string(c.name) + " layer " + std::to_string(li) + " W[" + std::to_string(idx) + "]");
    }
    const Eigen::Index bi =
        static_cast<Eigen::Index>(rng.UniformInt(static_cast<uint64_t>(l.bias.size())));
    const float saved = l.bias[bi];
    l.bias[bi] = saved + h;
    const double up = Loss(net, x, coef);
    l.bias[bi] = saved - h;
    const double down = Loss(net, x, coef);
    l.bias[bi] = saved;
    ExpectClose(bg[bi], (up - down) / (2 * h), std::string(c.name) + " bias");
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Matrix xp = x, xm = x;
    xp.data()[i] += h;
    xm.data()[i] -= h;
    ExpectClose(in_grad.data()[i], (Loss(net, xp, coef) - Loss(net, xm, coef)) / (2 * h),
                std::string(c.name) + " input " + std::to_string(i));
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, MlpGradient, ::testing::Range(0, 6));

TEST(Mlp, BatchedForwardEqualsPerSampleForward) {
  Rng rng(3);
  Mlp net = Mlp::Make(3, {32, 64, 64}, Activation::kTanh, 1, Activation::kTanh, 64, rng);
  Matrix x(3, 64);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
  Matrix batched = net.Forward(x);
  for (int j = 0; j < 64; ++j) {
    EXPECT_NEAR(net.Forward(x.col(j))(0, 0), batched(0, j), 1e-5f);
  }
}

TEST(Mlp, CopyIsDeepAndSoftUpdateInterpolates) {
  Rng rng(4);
  Mlp a = Mlp::Make(2, {4}, Activation::kRelu, 1, Activation::kIdentity, 4, rng);
  Mlp b = Mlp::Make(2, {4}, Activation::kRelu, 1, Activation::kIdentity, 4, rng);
  Mlp copy = a;
  EXPECT_EQ(copy.FlatParams(), a.FlatParams());
  copy.mutable_layer(0).weight(0, 0) += 1.0f;
  EXPECT_NE(copy.FlatParams(), a.FlatParams());  // not aliased
  const auto pa = a.FlatParams(), pb = b.FlatParams();
  a.SoftUpdateFrom(b, 0.25f);
  const auto mixed = a.FlatParams();
  for (size_t i = 0; i < mixed.size(); ++i) {
    EXPECT_NEAR(mixed[i], 0.25f * pb[i] + 0.75f * pa[i], 1e-6f);
  }
  a.CopyParamsFrom(b);
  EXPECT_EQ(a.FlatParams(), b.FlatParams());
}

TEST(Mlp, ProtoRoundTripPreservesOutputs) {
  Rng rng(5);
  Mlp net = Mlp::Make(3, {8, 8}, Activation::kTanh, 1, Activation::kTanh, 4, rng);
  auto restored = Mlp::FromProto(net.ToProto(), 4);
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  Matrix x = Matrix::Random(3, 4);
  Matrix y1 = net.Forward(x);
  Matrix y2 = restored->Forward(x);
  EXPECT_EQ(y1, y2);
}

TEST(Mlp, FromProtoRejectsMalformedShapes) {
  Rng rng(6);
  Mlp net = Mlp::Make(3, {8}, Activation::kTanh, 1, Activation::kTanh, 4, rng);
  model::MlpProto p = net.ToProto();
  p.mutable_layers(1)->set_input_dim(7);
  auto r = Mlp::FromProto(p, 4);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("layer 1"), std::string::npos);
  p = net.ToProto();
  p.mutable_layers(0)->mutable_weights()->RemoveLast();
  EXPECT_FALSE(Mlp::FromProto(p, 4).ok());
  p = net.ToProto();
  p.mutable_layers(0)->set_weights(0, std::nanf(""));
  EXPECT_FALSE(Mlp::FromProto(p, 4).ok());
}

TEST(Mlp, SetFlatParamsRejectsWrongShapeAndKeepsWeights) {
  Rng rng(7);
  Mlp net = Mlp::Make(2, {4}, Activation::kTanh, 1, Activation::kTanh, 4, rng);
  const auto before = net.FlatParams();
  std::vector<float> params(before.size(), 0.5f);
  Status s = net.SetFlatParams({3, 4, 1}, net.Activations(), params.data(), params.size());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("3x4x1"), std::string::npos) << s.message();
  params[2] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(
      net.SetFlatParams(net.LayerSizes(), net.Activations(), params.data(), params.size()).ok());
  EXPECT_EQ(net.FlatParams(), before);
  params[2] = 0.5f;
  EXPECT_TRUE(
      net.SetFlatParams(net.LayerSizes(), net.Activations(), params.data(), params.size()).ok());
  EXPECT_EQ(net.FlatParams(), params);
}

TEST(Adam, MinimisesAQuadratic) {
  // Fit y = 2x - 1 with a linear layer: Adam should drive the loss near 0.
  Rng rng(8);
  Mlp net = Mlp::Make(1, {}, Activation::kIdentity, 1, Activation::kIdentity, 16, rng);
  Adam opt(net, {0.05f, 0.9f, 0.999f, 1e-8f});
  Matrix x(1, 16), grad(1, 16);
  for (int j = 0; j < 16; ++j) x(0, j) = -1.0f + 2.0f * static_cast<float>(j) / 15.0f;
  double loss = 0;
  for (int it = 0; it < 500; ++it) {
    auto y = net.Forward(x);
    loss = 0;
    for (int j = 0; j < 16; ++j) {
      const float err = y(0, j) - (2.0f * x(0, j) - 1.0f);
      loss += err * err / 16.0;
      grad(0, j) = 2.0f * err / 16.0f;
    }
    net.Backward(grad, true, false);
    opt.Step(&net);
  }
  EXPECT_LT(loss, 1e-4);
  EXPECT_NEAR(net.layer(0).weight(0, 0), 2.0f, 1e-2f);
}

}  // namespace
}  // namespace airdrop
