#include "learner/ddpg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>

#include "common/config/config_validate.h"
#include "common/rl/networks.h"
#include "common/sim/dynamics.h"
#include "common/sim/tasks.h"

namespace airdrop {

DdpgOptions DdpgOptions::FromConfig(const config::RunConfig& cfg) {
  // The limits are the configuration's (common/config/config_validate.h), which
  // BuildConfig() has checked: a config that fails them here is a bug.
  for (const Status& valid :
       {config::ValidateAgent(cfg.agent(), ObservationSize(EnvParams::FromConfig(cfg))),
        config::ValidateReplay(cfg.replay())}) {
    if (!valid.ok()) {
      std::fprintf(stderr, "DdpgOptions::FromConfig: invalid configuration: %s\n",
                   valid.message().c_str());
      std::abort();
    }
  }
  DdpgOptions o;
  NetworkShape shape = NetworkShape::FromConfig(cfg);  // as an actor's initial network
  o.state_dim = shape.state_dim;
  o.actor_hidden = std::move(shape.actor_hidden);
  o.critic_hidden = std::move(shape.critic_hidden);
  o.max_batch = shape.max_batch;
  const auto& a = cfg.agent();
  o.actor_lr = static_cast<float>(a.actor_lr());
  o.critic_lr = static_cast<float>(a.critic_lr());
  // One transition spans action_repeat steps (common/rl/rollout.h): gamma^k.
  o.gamma = static_cast<float>(std::pow(a.gamma(), std::max(1, a.action_repeat())));
  o.tau = static_cast<float>(a.tau());
  o.adam_beta1 = static_cast<float>(a.adam_beta1());
  o.adam_beta2 = static_cast<float>(a.adam_beta2());
  o.adam_eps = static_cast<float>(a.adam_eps());
  o.twin_critics = a.twin_critics();
  o.policy_delay = a.policy_delay();
  o.target_noise = static_cast<float>(a.target_noise());
  o.target_noise_clip = static_cast<float>(a.target_noise_clip());
  o.grad_clip_norm = static_cast<float>(a.grad_clip_norm());
  o.reward_scale = static_cast<float>(a.reward_scale());
  o.policy_smoothness = static_cast<float>(a.policy_smoothness());
  o.init_seed = a.init_seed();
  return o;
}

Ddpg::Ddpg(const DdpgOptions& options) : options_(options), rng_(options.init_seed, 0xDD96) {
  // common/rl/networks.h: the same initial actor as an actor process builds.
  InitialNetworks init =
      MakeInitialNetworks(NetworkShape{options_.state_dim, options_.actor_hidden,
                                       options_.critic_hidden, options_.max_batch},
                          options_.init_seed, options_.twin_critics);
  actor_ = std::move(init.actor);
  critic_ = std::move(init.critic);
  target_actor_ = actor_;
  target_critic_ = critic_;
  actor_opt_ = Adam(
      actor_, {options_.actor_lr, options_.adam_beta1, options_.adam_beta2, options_.adam_eps});
  critic_opt_ = Adam(
      critic_, {options_.critic_lr, options_.adam_beta1, options_.adam_beta2, options_.adam_eps});
  if (options_.twin_critics) {
    critic2_ = std::move(init.critic2);
    target_critic2_ = critic2_;
    critic2_opt_ = Adam(critic2_, critic_opt_.options());
  }
  critic_input_ = Matrix::Zero(options_.state_dim + 1, options_.max_batch);
  target_input_ = Matrix::Zero(options_.state_dim + 1, options_.max_batch);
  grad_q_ = Matrix::Zero(1, options_.max_batch);
  targets_ = Vector::Zero(options_.max_batch);
  next_policy_action_ = Vector::Zero(options_.max_batch);
}

Status Ddpg::ValidateBatch(const TrainingBatch& b) const {
  if (b.count < 1 || b.count > options_.max_batch) {
    return Status::Error("batch count " + std::to_string(b.count) + " outside [1, " +
                         std::to_string(options_.max_batch) + "]");
  }
  if (b.state_dim != options_.state_dim) {
    return Status::Error("batch state_dim " + std::to_string(b.state_dim) + " != network's " +
                         std::to_string(options_.state_dim));
  }
  if (!b.states || !b.actions || !b.rewards || !b.next_states || !b.terminals) {
    return Status::Error("batch is missing a field");
  }
  const size_t n = static_cast<size_t>(b.count);
  const size_t ns = n * static_cast<size_t>(b.state_dim);
  auto check = [](const float* v, size_t count, const char* name) -> Status {
    for (size_t i = 0; i < count; ++i) {
      if (!std::isfinite(v[i])) {
        return Status::Error(std::string("non-finite ") + name + " at index " + std::to_string(i));
      }
    }
    return Status::Ok();
  };
  for (const Status& s : {check(b.states, ns, "state"), check(b.next_states, ns, "next_state"),
                          check(b.actions, n, "action"), check(b.rewards, n, "reward"),
                          b.weights ? check(b.weights, n, "weight") : Status::Ok()}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

void Ddpg::ClipAndStep(Mlp* net, Adam* optimiser) const {
  if (options_.grad_clip_norm > 0.0f) {
    const double norm = std::sqrt(net->GradSquaredNorm());
    if (norm > options_.grad_clip_norm) {
      net->ScaleGrads(static_cast<float>(options_.grad_clip_norm / norm));
    }
  }
  optimiser->Step(net);
}

double Ddpg::TrainCritic(Mlp* critic, Adam* optimiser, const TrainingBatch& b,
                         std::vector<float>* abs_td, double* mean_q) {
  const Eigen::Index n = b.count;
  auto q = critic->Forward(critic_input_.leftCols(n));
  double loss = 0.0, q_sum = 0.0;
  const float inv_n = 1.0f / static_cast<float>(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const float td = targets_[j] - q(0, j);  // Eq. 22
    const float w = b.weights ? b.weights[j] : 1.0f;
    loss += static_cast<double>(w * td * td);
    q_sum += q(0, j);
    grad_q_(0, j) = -2.0f * w * td * inv_n;  // d/dq of mean(w td^2): Eq. 30
    if (abs_td) (*abs_td)[static_cast<size_t>(j)] = std::abs(td);
  }
  critic->Backward(grad_q_.leftCols(n), /*param_grads=*/true, /*input_grad=*/false);
  ClipAndStep(critic, optimiser);
  if (mean_q) *mean_q = q_sum / static_cast<double>(n);
  return loss / static_cast<double>(n);
}

Status Ddpg::Update(const TrainingBatch& b, std::vector<float>* abs_td, UpdateStats* stats) {
  if (Status s = ValidateBatch(b); !s.ok()) return s;
  const Eigen::Index n = b.count;
  const Eigen::Index dim = b.state_dim;
  abs_td->resize(static_cast<size_t>(n));
  const ConstMatrixMap states(b.states, dim, n);
  const ConstMatrixMap next_states(b.next_states, dim, n);

  // Target y = r + gamma Q'(s', mu'(s')), y = r at a terminal state (Eq. 23).
  auto next_action = target_actor_.Forward(next_states);
  target_input_.topLeftCorner(dim, n) = next_states;
  for (Eigen::Index j = 0; j < n; ++j) {
    float a = next_action(0, j);
    if (options_.target_noise > 0.0f) {  // TD3 target-policy smoothing
      const float eps = static_cast<float>(rng_.Normal()) * options_.target_noise;
      a += std::clamp(eps, -options_.target_noise_clip, options_.target_noise_clip);
      a = std::clamp(a, -1.0f, 1.0f);
    }
    target_input_(dim, j) = a;
  }
  {
    auto q_next = target_critic_.Forward(target_input_.leftCols(n));
    for (Eigen::Index j = 0; j < n; ++j) targets_[j] = q_next(0, j);
  }
  if (options_.twin_critics) {  // TD3 clipped double Q
    auto q_next2 = target_critic2_.Forward(target_input_.leftCols(n));
    for (Eigen::Index j = 0; j < n; ++j) targets_[j] = std::min(targets_[j], q_next2(0, j));
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const float bootstrap = b.terminals[j] ? 0.0f : options_.gamma * targets_[j];
    targets_[j] = options_.reward_scale * b.rewards[j] + bootstrap;
  }

  // Critic step on the importance-weighted TD error.
  critic_input_.topLeftCorner(dim, n) = states;
  for (Eigen::Index j = 0; j < n; ++j) critic_input_(dim, j) = b.actions[j];
  UpdateStats local;
  local.critic_loss = TrainCritic(&critic_, &critic_opt_, b, abs_td, &local.mean_q);
  if (options_.twin_critics) TrainCritic(&critic2_, &critic2_opt_, b, nullptr, nullptr);

  ++updates_;
  if (updates_ % options_.policy_delay == 0) {
    // Actor step: ascend Q(s, mu(s)) through dQ/da (Eq. 26).
    if (options_.policy_smoothness > 0.0f) {
      // mu(s') first: the Backward below needs the activations of mu(s).
      next_policy_action_.head(n) = actor_.Forward(next_states).row(0).transpose();
    }
    auto action = actor_.Forward(states);
    critic_input_.row(dim).head(n) = action;
    auto q_pi = critic_.Forward(critic_input_.leftCols(n));
    local.actor_objective = static_cast<double>(q_pi.sum()) / static_cast<double>(n);
    grad_q_.leftCols(n).setConstant(-1.0f / static_cast<float>(n));
    auto input_grad =
        critic_.Backward(grad_q_.leftCols(n), /*param_grads=*/false, /*input_grad=*/true);
    // Copy dQ/da into contiguous scratch: a row of a column-major block would
    // make Eigen::Ref materialise (allocate) a temporary.
    grad_q_.leftCols(n) = input_grad.row(dim);
    if (options_.policy_smoothness > 0.0f) {
      // d/dmu(s) of mean over the batch of lambda (mu(s) - mu(s'))^2, mu(s') fixed.
      const float scale = 2.0f * options_.policy_smoothness / static_cast<float>(n);
      for (Eigen::Index j = 0; j < n; ++j) {
        if (!b.terminals[j]) grad_q_(0, j) += scale * (action(0, j) - next_policy_action_[j]);
      }
    }
    actor_.Backward(grad_q_.leftCols(n), /*param_grads=*/true, /*input_grad=*/false);
    ClipAndStep(&actor_, &actor_opt_);
    local.actor_updated = true;

    // Soft target updates (Eq. 32).
    target_actor_.SoftUpdateFrom(actor_, options_.tau);
    target_critic_.SoftUpdateFrom(critic_, options_.tau);
    if (options_.twin_critics) target_critic2_.SoftUpdateFrom(critic2_, options_.tau);
  }
  if (stats) *stats = local;
  if (!std::isfinite(local.critic_loss) || !actor_.AllFinite() || !critic_.AllFinite()) {
    return Status::Error("update produced non-finite values (critic loss " +
                         std::to_string(local.critic_loss) + ")");
  }
  return Status::Ok();
}

float Ddpg::Act(const float* state) {
  const ConstMatrixMap s(state, options_.state_dim, 1);
  return actor_.Forward(s)(0, 0);
}

model::RngProto RngToProto(const Rng& rng) {
  const RngState state = rng.state();
  model::RngProto proto;
  for (const uint64_t word : state.words) {
    proto.add_words(word);
  }
  proto.set_spare_normal(state.spare_normal);
  proto.set_spare_normal_pending(state.has_spare_normal);
  return proto;
}

Status RngFromProto(const model::RngProto& proto, Rng* rng) {
  if (proto.words_size() != 4) {
    return Status::Error("rng state has " + std::to_string(proto.words_size()) +
                         " words, expected 4");
  }
  RngState state;
  for (int i = 0; i < 4; ++i) {
    state.words[static_cast<size_t>(i)] = proto.words(i);
  }
  state.spare_normal = proto.spare_normal();
  state.has_spare_normal = proto.spare_normal_pending();
  if (!std::isfinite(state.spare_normal) || !rng->set_state(state)) {
    return Status::Error("rng state is invalid");
  }
  return Status::Ok();
}

model::CheckpointProto Ddpg::ToCheckpoint() const {
  model::CheckpointProto c;
  *c.mutable_policy()->mutable_actor() = actor_.ToProto();
  c.mutable_policy()->set_version(static_cast<uint64_t>(updates_));
  *c.mutable_critic() = critic_.ToProto();
  *c.mutable_target_actor() = target_actor_.ToProto();
  *c.mutable_target_critic() = target_critic_.ToProto();
  *c.mutable_actor_optimizer() = actor_opt_.ToProto();
  *c.mutable_critic_optimizer() = critic_opt_.ToProto();
  if (options_.twin_critics) {
    *c.mutable_critic2() = critic2_.ToProto();
    *c.mutable_target_critic2() = target_critic2_.ToProto();
    *c.mutable_critic2_optimizer() = critic2_opt_.ToProto();
  }
  *c.mutable_rng() = RngToProto(rng_);
  c.set_updates(static_cast<uint64_t>(updates_));
  return c;
}

namespace {

// "2-32-64-1 (tanh)": layer sizes and the hidden activation.
std::string SizesText(const Mlp& net) {
  std::string text;
  for (const uint32_t size : net.LayerSizes()) {
    if (!text.empty()) {
      text += '-';
    }
    text += std::to_string(size);
  }
  if (net.num_layers() > 0) {
    text += " (";
    text += ActivationName(net.layer(0).activation);
    text += ')';
  }
  return text;
}

// Loads `proto` as a network shaped like `like`; the message names `part`.
StatusOr<Mlp> LoadNetwork(const model::MlpProto& proto, const Mlp& like, int max_batch,
                          const std::string& part) {
  auto net = Mlp::FromProto(proto, max_batch);
  if (!net.ok()) {
    return Status::Error("checkpoint " + part + ": " + net.status().message());
  }
  if (!net->SameShape(like)) {
    return Status::Error("checkpoint " + part + " has layers " + SizesText(*net) +
                         ", the configuration " + SizesText(like) +
                         " (another task or network size?)");
  }
  return net;
}

// Restores `proto` into a copy of `optimizer` (which steps `net`).
StatusOr<Adam> LoadOptimizer(bool present, const model::AdamProto& proto, const Adam& optimizer,
                             const Mlp& net, const std::string& part) {
  if (!present) {
    return Status::Error("checkpoint has no " + part + " state (written by an older airdrop?)");
  }
  Adam restored = optimizer;
  if (Status s = restored.LoadProto(proto, net); !s.ok()) {
    return Status::Error("checkpoint " + part + ": " + s.message());
  }
  return restored;
}

}  // namespace

Status Ddpg::LoadCheckpoint(const model::CheckpointProto& c) {
  // Everything is checked into copies first, then committed.
  const int batch = options_.max_batch;
  if (c.has_critic2() != options_.twin_critics) {
    return Status::Error(options_.twin_critics
                             ? "checkpoint has no twin critic, the configuration has one"
                             : "checkpoint has a twin critic, the configuration has none");
  }
  auto actor = LoadNetwork(c.policy().actor(), actor_, batch, "actor");
  auto critic = LoadNetwork(c.critic(), critic_, batch, "critic");
  auto target_actor = LoadNetwork(c.target_actor(), actor_, batch, "target_actor");
  auto target_critic = LoadNetwork(c.target_critic(), critic_, batch, "target_critic");
  for (const auto* r : {&actor, &critic, &target_actor, &target_critic}) {
    if (!r->ok()) {
      return r->status();
    }
  }
  auto actor_opt = LoadOptimizer(c.has_actor_optimizer(), c.actor_optimizer(), actor_opt_, actor_,
                                 "actor optimiser");
  auto critic_opt = LoadOptimizer(c.has_critic_optimizer(), c.critic_optimizer(), critic_opt_,
                                  critic_, "critic optimiser");
  if (!actor_opt.ok()) {
    return actor_opt.status();
  }
  if (!critic_opt.ok()) {
    return critic_opt.status();
  }
  std::optional<Mlp> critic2, target_critic2;
  std::optional<Adam> critic2_opt;
  if (options_.twin_critics) {
    auto net = LoadNetwork(c.critic2(), critic_, batch, "critic2");
    auto target = LoadNetwork(c.target_critic2(), critic_, batch, "target_critic2");
    auto opt = LoadOptimizer(c.has_critic2_optimizer(), c.critic2_optimizer(), critic2_opt_,
                             critic2_, "critic2 optimiser");
    if (!net.ok()) {
      return net.status();
    }
    if (!target.ok()) {
      return target.status();
    }
    if (!opt.ok()) {
      return opt.status();
    }
    critic2 = std::move(net.value());
    target_critic2 = std::move(target.value());
    critic2_opt = std::move(opt.value());
  }
  if (!c.has_rng()) {
    return Status::Error("checkpoint has no rng state (written by an older airdrop?)");
  }
  Rng rng = rng_;
  if (Status s = RngFromProto(c.rng(), &rng); !s.ok()) {
    return Status::Error("checkpoint " + s.message());
  }

  actor_.CopyParamsFrom(*actor);
  critic_.CopyParamsFrom(*critic);
  target_actor_.CopyParamsFrom(*target_actor);
  target_critic_.CopyParamsFrom(*target_critic);
  actor_opt_ = std::move(actor_opt.value());
  critic_opt_ = std::move(critic_opt.value());
  if (options_.twin_critics) {
    critic2_.CopyParamsFrom(*critic2);
    target_critic2_.CopyParamsFrom(*target_critic2);
    critic2_opt_ = std::move(*critic2_opt);
  }
  rng_ = rng;
  updates_ = static_cast<int64_t>(c.updates());
  return Status::Ok();
}

}  // namespace airdrop
