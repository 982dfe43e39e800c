// Benchmarks of a full-state checkpoint of the default guidance run: the
// replay table (10 000 items, state_dim 3) and the learner's networks, from
// taking the snapshot to durable bytes in a file. Run via deploy/bench.sh.
//   BM_TableSnapshot            ReplayTable::Snapshot() alone (the time the
//                               table's lock is held is a part of it)
//   BM_TableToBytes             Snapshot + ToProto + SerializeToString
//   BM_TableAndLearnerToBytes   ... + Ddpg::ToCheckpoint().SerializeToString
//   BM_CheckpointToFile         ... + write to a file in /tmp and fsync
// The "bytes" counter is the size of what is serialised (of the snapshot's
// arrays for BM_TableSnapshot).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/base/random.h"
#include "common/config/config.h"
#include "learner/ddpg.h"
#include "replay/table_checkpoint.h"
#include "replay/table_config.h"

namespace airdrop {
namespace {

constexpr int kGuidanceStateDim = 3;

// The default guidance table, filled past its capacity (so the ring has
// wrapped) with random transitions and priorities.
std::unique_ptr<replay::ReplayTable> FullGuidanceTable(benchmark::State& state) {
  const config::RunConfig cfg = config::DefaultConfig(config::GUIDANCE);
  StatusOr<std::unique_ptr<replay::ReplayTable>> table =
      replay::MakeReplayTable(cfg, kGuidanceStateDim);
  if (!table.ok()) {
    state.SkipWithError(table.status().message().c_str());
    return nullptr;
  }
  const std::size_t count = (*table)->capacity() + (*table)->capacity() / 4;
  const std::size_t dim = kGuidanceStateDim;
  Rng rng(3);
  std::vector<float> states(count * dim), next_states(count * dim), actions(count), rewards(count),
      abs_td(count);
  std::vector<std::uint8_t> terminals(count);
  for (std::size_t i = 0; i < count; ++i) {
    for (std::size_t d = 0; d < dim; ++d) {
      states[i * dim + d] = static_cast<float>(rng.Normal());
      next_states[i * dim + d] = static_cast<float>(rng.Normal());
    }
    actions[i] = static_cast<float>(rng.Uniform(-1, 1));
    rewards[i] = static_cast<float>(rng.Normal());
    abs_td[i] = static_cast<float>(rng.Uniform());
    terminals[i] = static_cast<std::uint8_t>(rng.Uniform() < 0.01);
  }
  const replay::TransitionBatchView batch{.count = count,
                                          .state_dim = dim,
                                          .action_dim = 1,
                                          .states = states.data(),
                                          .actions = actions.data(),
                                          .rewards = rewards.data(),
                                          .next_states = next_states.data(),
                                          .terminals = terminals.data()};
  if (Status status = (*table)->Insert(batch, abs_td.data()); !status.ok()) {
    state.SkipWithError(status.message().c_str());
    return nullptr;
  }
  return std::move(table).value();
}

std::size_t SnapshotBytes(const replay::ReplayTableSnapshot& s) {
  return s.keys.size() * sizeof(std::uint64_t) +
         (s.states.size() + s.actions.size() + s.rewards.size() + s.next_states.size()) *
             sizeof(float) +
         s.terminals.size() + s.priorities.size() * sizeof(double) +
         s.selector_order.size() * sizeof(std::uint64_t);
}

// The replay table's checkpoint bytes.
void TableToBytes(const replay::ReplayTable& table, model::ReplayTableState* proto,
                  std::string* bytes) {
  replay::ToProto(table.Snapshot(), proto);
  proto->SerializeToString(bytes);
}

// The replay table's and the learner's checkpoint bytes: two messages, which
// a checkpoint file would frame (at no measurable cost).
void CheckpointToBytes(const replay::ReplayTable& table, const Ddpg& ddpg,
                       model::ReplayTableState* proto, std::string* table_bytes,
                       std::string* learner_bytes) {
  TableToBytes(table, proto, table_bytes);
  ddpg.ToCheckpoint().SerializeToString(learner_bytes);
}

bool WriteAndSync(const std::string& path, const std::string& a, const std::string& b) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    return false;
  }
  bool ok = true;
  for (const std::string* part : {&a, &b}) {
    std::size_t done = 0;
    while (ok && done < part->size()) {
      const ssize_t written = ::write(fd, part->data() + done, part->size() - done);
      ok = written > 0;
      done += ok ? static_cast<std::size_t>(written) : 0;
    }
  }
  ok = ok && ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

void BM_TableSnapshot(benchmark::State& state) {
  const std::unique_ptr<replay::ReplayTable> table = FullGuidanceTable(state);
  if (table == nullptr) {
    return;
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    const replay::ReplayTableSnapshot snapshot = table->Snapshot();
    bytes = SnapshotBytes(snapshot);
    benchmark::DoNotOptimize(snapshot.states.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["items"] = static_cast<double>(table->size());
}
BENCHMARK(BM_TableSnapshot)->Unit(benchmark::kMicrosecond);

void BM_TableToBytes(benchmark::State& state) {
  const std::unique_ptr<replay::ReplayTable> table = FullGuidanceTable(state);
  if (table == nullptr) {
    return;
  }
  model::ReplayTableState proto;
  std::string bytes;
  for (auto _ : state) {
    TableToBytes(*table, &proto, &bytes);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_TableToBytes)->Unit(benchmark::kMicrosecond);

void BM_TableAndLearnerToBytes(benchmark::State& state) {
  const std::unique_ptr<replay::ReplayTable> table = FullGuidanceTable(state);
  if (table == nullptr) {
    return;
  }
  const Ddpg ddpg(DdpgOptions::FromConfig(config::DefaultConfig(config::GUIDANCE)));
  model::ReplayTableState proto;
  std::string table_bytes;
  std::string learner_bytes;
  for (auto _ : state) {
    CheckpointToBytes(*table, ddpg, &proto, &table_bytes, &learner_bytes);
    benchmark::DoNotOptimize(learner_bytes.data());
  }
  state.counters["bytes"] = static_cast<double>(table_bytes.size() + learner_bytes.size());
  state.counters["learner_bytes"] = static_cast<double>(learner_bytes.size());
}
BENCHMARK(BM_TableAndLearnerToBytes)->Unit(benchmark::kMicrosecond);

void BM_CheckpointToFile(benchmark::State& state) {
  const std::unique_ptr<replay::ReplayTable> table = FullGuidanceTable(state);
  if (table == nullptr) {
    return;
  }
  const Ddpg ddpg(DdpgOptions::FromConfig(config::DefaultConfig(config::GUIDANCE)));
  const std::string path = "/tmp/airdrop_checkpoint_bench." + std::to_string(::getpid());
  model::ReplayTableState proto;
  std::string table_bytes;
  std::string learner_bytes;
  for (auto _ : state) {
    CheckpointToBytes(*table, ddpg, &proto, &table_bytes, &learner_bytes);
    if (!WriteAndSync(path, table_bytes, learner_bytes)) {
      state.SkipWithError(("cannot write " + path).c_str());
      break;
    }
  }
  ::unlink(path.c_str());
  state.counters["bytes"] = static_cast<double>(table_bytes.size() + learner_bytes.size());
}
BENCHMARK(BM_CheckpointToFile)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace airdrop

BENCHMARK_MAIN();
