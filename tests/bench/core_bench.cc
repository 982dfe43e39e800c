// Benchmarks of the hot paths of the core: UAV step, actor forward and the
// DDPG update. Run via deploy/bench.sh, which writes JSON.
#include <benchmark/benchmark.h>

#include <vector>

#include "common/config/config.h"
#include "common/nn/mlp.h"
#include "common/sim/uav_env.h"
#include "learner/ddpg.h"

namespace airdrop {
namespace {

// The environment as each task is configured by default (its reward
// shaping included), as the actors step it; task 3 is drop without the
// planner's command in the observation (env.observe_planner=false, the
// previous default).
void BM_UavStep(benchmark::State& state) {
  const config::Task task = state.range(0) == 0   ? config::TURN_ROUND
                            : state.range(0) == 1 ? config::GUIDANCE
                                                  : config::DROP;
  auto cfg = config::BuildConfig("", task, {});
  if (!cfg.ok()) {
    state.SkipWithError(cfg.status().message().c_str());
    return;
  }
  EnvParams p = EnvParams::FromConfig(*cfg);
  p.max_steps = 1 << 30;
  if (state.range(0) == 3) p.observe_planner = false;
  const int n = static_cast<int>(state.range(1));
  VecEnv env(p, n);
  for (int i = 0; i < n; ++i) env.Reset(i, 1, static_cast<uint64_t>(i));
  std::vector<float> actions(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    actions[static_cast<size_t>(i)] = 0.01f * static_cast<float>(i % 50) - 0.25f;
  }
  StepOutput out;
  int64_t steps = 0;
  for (auto _ : state) {
    env.Step(actions.data(), &out);
    for (int i = 0; i < n; ++i) {
      if (out.done[static_cast<size_t>(i)]) env.Reset(i, 2, static_cast<uint64_t>(steps + i));
    }
    steps += n;
    benchmark::DoNotOptimize(out.reward.data());
  }
  state.SetItemsProcessed(steps);
  state.counters["ns_per_env_step"] = benchmark::Counter(
      static_cast<double>(steps) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) == 3 ? "drop, without the planner row"
                                     : config::TaskName(p.task).c_str());
}
BENCHMARK(BM_UavStep)
    ->ArgNames({"task", "envs"})
    ->Args({0, 256})
    ->Args({1, 256})
    ->Args({2, 256})
    ->Args({3, 256})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({3, 1});

void BM_ActorForwardGuidance(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0));
  Rng rng(1);
  Mlp actor = Mlp::Make(3, {32, 64, 64}, Activation::kTanh, 1, Activation::kTanh, batch, rng);
  Matrix x = Matrix::Random(3, batch);
  for (auto _ : state) {
    auto y = actor.Forward(x);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["ns_per_state"] = benchmark::Counter(
      static_cast<double>(batch) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ActorForwardGuidance)->Arg(1)->Arg(64);

// A batch of random transitions for the update benchmarks.
struct RandomBatch {
  RandomBatch(int batch_size, int dim) : batch(batch_size), state_dim(dim) {
    Rng rng(2);
    const size_t n = static_cast<size_t>(batch), sd = n * static_cast<size_t>(state_dim);
    s.resize(sd);
    s2.resize(sd);
    a.resize(n);
    r.resize(n);
    w.resize(n);
    t.assign(n, 0);
    for (auto& v : s) v = static_cast<float>(rng.Normal());
    for (auto& v : s2) v = static_cast<float>(rng.Normal());
    for (auto& v : a) v = static_cast<float>(rng.Uniform(-1, 1));
    for (auto& v : r) v = static_cast<float>(rng.Normal());
    for (auto& v : w) v = static_cast<float>(rng.Uniform());
  }
  TrainingBatch view() const {
    return {batch, state_dim, s.data(), a.data(), r.data(), s2.data(), t.data(), w.data()};
  }
  int batch, state_dim;
  std::vector<float> s, s2, a, r, w;
  std::vector<uint8_t> t;
};

// The benchmark loop: updates of `ddpg` on one random batch.
void TimeUpdates(benchmark::State& state, Ddpg& ddpg, int batch, int state_dim) {
  const RandomBatch data(batch, state_dim);
  const TrainingBatch b = data.view();
  std::vector<float> td(static_cast<size_t>(batch));
  UpdateStats stats;
  for (auto _ : state) {
    if (!ddpg.Update(b, &td, &stats).ok()) state.SkipWithError("update failed");
    benchmark::DoNotOptimize(td.data());
  }
}

void BM_DdpgUpdate(benchmark::State& state) {
  const bool guidance = state.range(0) == 1;
  const int batch = static_cast<int>(state.range(1));
  DdpgOptions o;
  o.state_dim = guidance ? 3 : 2;
  o.actor_hidden = guidance ? std::vector<int>{32, 64, 64} : std::vector<int>{32, 64};
  o.critic_hidden = guidance ? std::vector<int>{32, 64, 64, 64} : std::vector<int>{32, 64};
  o.max_batch = batch;
  Ddpg ddpg(o);
  TimeUpdates(state, ddpg, batch, o.state_dim);
  // FLOPs of one update: forward 2 flops per weight per sample; backward 4
  // (weights and inputs) or 2 (inputs only); Adam and soft update ignored.
  const double actor_w = static_cast<double>(ddpg.actor().num_params());
  const double critic_w = static_cast<double>(ddpg.critic().num_params());
  const double flops = static_cast<double>(batch) *
                       (2 * actor_w + 2 * critic_w +   // targets
                        2 * critic_w + 4 * critic_w +  // critic fwd + bwd
                        2 * actor_w + 2 * critic_w + 2 * critic_w + 4 * actor_w);  // actor step
  state.counters["us_per_update"] = benchmark::Counter(
      1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["GFLOPS"] =
      benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(guidance ? "guidance" : "turn_round");
}
BENCHMARK(BM_DdpgUpdate)
    ->ArgNames({"guidance", "batch"})
    ->Args({1, 64})
    ->Args({1, 256})
    ->Args({0, 32});

// The update exactly as airdrop-train and the cluster run it by default
// (config defaults of the task: for guidance, twin critics with a delayed
// actor step), on a batch of the configured size.
void BM_DdpgUpdateDefaultConfig(benchmark::State& state) {
  const bool guidance = state.range(0) == 1;
  auto cfg = config::BuildConfig("", guidance ? config::GUIDANCE : config::TURN_ROUND, {});
  if (!cfg.ok()) {
    state.SkipWithError(cfg.status().message().c_str());
    return;
  }
  DdpgOptions o = DdpgOptions::FromConfig(*cfg);
  const int batch = cfg->replay().batch_size();
  o.max_batch = std::max(o.max_batch, batch);
  Ddpg ddpg(o);
  TimeUpdates(state, ddpg, batch, o.state_dim);
  state.counters["us_per_update"] = benchmark::Counter(
      1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(guidance ? "guidance" : "turn_round") +
                 (o.twin_critics ? ", twin critics" : "") + ", batch " + std::to_string(batch));
}
BENCHMARK(BM_DdpgUpdateDefaultConfig)->ArgNames({"guidance"})->Arg(1)->Arg(0);

}  // namespace
}  // namespace airdrop

BENCHMARK_MAIN();
