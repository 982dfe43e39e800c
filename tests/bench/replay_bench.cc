// Benchmarks of the replay hot paths. Targets on one core (spec §4 via
// the replay brief): a stratified batch of 64 from 10^6 items <= 5 us, 64
// priority updates <= 5 us, >= 5 million sum-tree inserts per second.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/base/random.h"
#include "common/base/status.h"
#include "replay/rate_limiter.h"
#include "replay/replay_table.h"
#include "replay/selectors/prioritized.h"
#include "replay/sum_tree.h"

namespace airdrop::replay {
namespace {

constexpr std::size_t kItems = 1'000'000;
constexpr std::size_t kBatch = 64;
constexpr std::size_t kStateDim = 3;

// The 10^6-item tree and table are built once and shared, because the
// benchmark library calls each function several times while it calibrates.
// Benchmarks that update them keep them full and valid.
SumTree& SharedTree() {
  static SumTree tree = [] {
    Rng rng(1);
    SumTree filled(kItems);
    for (std::size_t i = 0; i < kItems; ++i) {
      filled.Set(i, rng.Uniform(0.01, 2.0));
    }
    return filled;
  }();
  return tree;
}

// 64 stratified prefixes descended together, as PrioritizedSelector does.
void BM_SumTreeSample64(benchmark::State& state) {
  Rng rng(1);
  const SumTree& tree = SharedTree();
  std::vector<double> prefixes(kBatch);
  std::vector<std::size_t> leaves(kBatch);
  const double segment = tree.Total() / static_cast<double>(kBatch);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kBatch; ++i) {
      prefixes[i] = (static_cast<double>(i) + rng.Uniform()) * segment;
    }
    tree.FindMany(prefixes, leaves);
    benchmark::DoNotOptimize(leaves.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_SumTreeSample64);

// The same 64 descents one after the other (Find), for comparison.
void BM_SumTreeSample64Sequential(benchmark::State& state) {
  Rng rng(1);
  const SumTree& tree = SharedTree();
  const double segment = tree.Total() / static_cast<double>(kBatch);
  for (auto _ : state) {
    std::size_t checksum = 0;
    for (std::size_t i = 0; i < kBatch; ++i) {
      checksum += tree.Find((static_cast<double>(i) + rng.Uniform()) * segment);
    }
    benchmark::DoNotOptimize(checksum);
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_SumTreeSample64Sequential);

// Random leaves and priorities for `rounds` batches of 64, precomputed so
// that the update benchmarks time only the tree.
struct UpdateBatches {
  UpdateBatches(std::size_t rounds, Rng& rng)
      : indices(rounds * kBatch), priorities(rounds * kBatch) {
    for (std::size_t i = 0; i < indices.size(); ++i) {
      indices[i] = rng.UniformInt(kItems);
      priorities[i] = rng.Uniform(0.01, 2.0);
    }
  }
  std::span<const std::size_t> Indices(std::size_t round) const {
    return {indices.data() + round * kBatch, kBatch};
  }
  std::span<const double> Priorities(std::size_t round) const {
    return {priorities.data() + round * kBatch, kBatch};
  }
  std::vector<std::size_t> indices;
  std::vector<double> priorities;
};
constexpr std::size_t kUpdateRounds = 1024;

// 64 priority updates at random leaves (the learner's write-back), batched.
void BM_SumTreeUpdate64(benchmark::State& state) {
  Rng rng(2);
  SumTree& tree = SharedTree();
  const UpdateBatches batches(kUpdateRounds, rng);
  std::size_t round = 0;
  for (auto _ : state) {
    tree.SetMany(batches.Indices(round), batches.Priorities(round));
    benchmark::ClobberMemory();
    round = (round + 1) % kUpdateRounds;
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_SumTreeUpdate64);

// The same 64 updates one Set at a time, for comparison.
void BM_SumTreeUpdate64Sequential(benchmark::State& state) {
  Rng rng(2);
  SumTree& tree = SharedTree();
  const UpdateBatches batches(kUpdateRounds, rng);
  std::size_t round = 0;
  for (auto _ : state) {
    const std::span<const std::size_t> indices = batches.Indices(round);
    const std::span<const double> priorities = batches.Priorities(round);
    for (std::size_t i = 0; i < kBatch; ++i) {
      tree.Set(indices[i], priorities[i]);
    }
    benchmark::ClobberMemory();
    round = (round + 1) % kUpdateRounds;
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_SumTreeUpdate64Sequential);

// Sequential Set over the ring, as FIFO inserts are.
void BM_SumTreeInsert(benchmark::State& state) {
  Rng rng(3);
  SumTree tree(kItems);
  std::size_t next = 0;
  for (auto _ : state) {
    tree.Set(next, 1.0);
    if (++next == kItems) {
      next = 0;
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SumTreeInsert);

struct TableData {
  explicit TableData(std::size_t count)
      : states(count * kStateDim, 0.5f),
        actions(count, 0.1f),
        rewards(count, 1.0f),
        next_states(count * kStateDim, 0.25f),
        terminals(count, 0) {}
  TransitionBatchView View(std::size_t offset, std::size_t count) const {
    return {.count = count,
            .state_dim = kStateDim,
            .action_dim = 1,
            .states = states.data() + offset * kStateDim,
            .actions = actions.data() + offset,
            .rewards = rewards.data() + offset,
            .next_states = next_states.data() + offset * kStateDim,
            .terminals = terminals.data() + offset};
  }
  std::vector<float> states, actions, rewards, next_states;
  std::vector<std::uint8_t> terminals;
};

const TableData& SharedData() {
  static const TableData data(kItems);
  return data;
}

// A full table of 10^6 transitions with random priorities.
ReplayTable& SharedTable() {
  static const std::unique_ptr<ReplayTable> table = [] {
    const ReplayTable::Options options{.capacity = kItems,
                                       .state_dim = kStateDim,
                                       .action_dim = 1,
                                       .alpha = 0.5,
                                       .priority_eps = 1e-4};
    std::unique_ptr<ReplayTable> filled =
        std::move(ReplayTable::Create(options, SelectorKind::kPrioritized,
                                      RateLimiter::Create(1.0, 1, 1e12).value()))
            .value();
    Rng rng(4);
    std::vector<float> abs_td_errors(kItems);
    for (float& e : abs_td_errors) {
      e = static_cast<float>(rng.Uniform(0.0, 2.0));
    }
    AIRDROP_CHECK(filled->Insert(SharedData().View(0, kItems), abs_td_errors.data()).ok());
    return filled;
  }();
  return *table;
}

// Full replay sample: selector, gather of all fields, importance weights.
void BM_TableSample64(benchmark::State& state) {
  ReplayTable& table = SharedTable();
  Rng rng(4);
  SampledBatch batch;
  for (auto _ : state) {
    if (!table.Sample(kBatch, 0.4, rng, &batch).ok()) {
      state.SkipWithError("sample failed");
      break;
    }
    benchmark::DoNotOptimize(batch.states.data());
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_TableSample64);

// Batches of 64 into a full table (so every insert also evicts).
void BM_TableInsert64(benchmark::State& state) {
  ReplayTable& table = SharedTable();
  Rng rng(5);
  std::vector<float> abs_td_errors(kBatch);
  std::size_t offset = 0;
  for (auto _ : state) {
    for (float& e : abs_td_errors) {
      e = static_cast<float>(rng.Uniform(0.0, 2.0));
    }
    if (!table.Insert(SharedData().View(offset, kBatch), abs_td_errors.data()).ok()) {
      state.SkipWithError("insert failed");
      break;
    }
    offset = (offset + kBatch) % (kItems - kBatch);
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_TableInsert64);

// The learner's write-back through the table: 64 keys from a sample.
void BM_TableUpdatePriorities64(benchmark::State& state) {
  ReplayTable& table = SharedTable();
  // Precomputed random keys and errors, so the loop times only the update.
  constexpr std::size_t kRounds = 1024;
  Rng rng(6);
  std::vector<std::uint64_t> keys(kRounds * kBatch);
  std::vector<float> abs_td_errors(kRounds * kBatch);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    keys[i] = rng.UniformInt(kItems);
    abs_td_errors[i] = static_cast<float>(rng.Uniform(0.0, 2.0));
  }
  const std::uint64_t oldest_key = table.inserts() - kItems;
  for (std::uint64_t& key : keys) {
    key += oldest_key;  // keys of items the table holds now
  }
  std::size_t round = 0;
  for (auto _ : state) {
    const std::span<const std::uint64_t> batch_keys(keys.data() + round * kBatch, kBatch);
    const std::span<const float> batch_errors(abs_td_errors.data() + round * kBatch, kBatch);
    if (!table.UpdatePriorities(batch_keys, batch_errors).ok()) {
      state.SkipWithError("update failed");
      break;
    }
    round = (round + 1) % kRounds;
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_TableUpdatePriorities64);

}  // namespace
}  // namespace airdrop::replay

BENCHMARK_MAIN();
