#!/usr/bin/env bash
# Runs the benchmarks (Google Benchmark, JSON out) and the PyTorch peer of
# the DDPG update in the same session, and prints the targets' table.
# Usage: deploy/bench.sh [OUT_DIR]   (default runs/bench)
# Benchmarks pin to one core (taskset) so "one core of this machine" holds.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/runs/bench}"
"$root/deploy/install_deps.sh" --extras
"$root/deploy/build.sh" release
mkdir -p "$out"
bin="$root/build/release/tests/bench"
pin="taskset -c 1"
command -v taskset >/dev/null || pin=""
reps=5
$pin "$bin/core_bench" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/core_bench.json" --benchmark_out_format=json >/dev/null
$pin "$bin/replay_bench" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/replay_bench.json" --benchmark_out_format=json >/dev/null
$pin "$bin/checkpoint_bench" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/checkpoint_bench.json" --benchmark_out_format=json >/dev/null
# PyTorch peer: Debian's python3-torch (1.13) with OpenBLAS, one thread.
peer="${TORCH_PEER:-$root/tests/bench/torch_ddpg_step.py}"
[[ -f "$peer" ]] || { echo "bench.sh: PyTorch peer not found at $peer (set TORCH_PEER)" >&2; exit 2; }
torch_line=""
for i in 1 2 3; do
  torch_line+="$($pin /usr/bin/python3 "$peer" 64 2000 guidance)"$'\n'
done
printf '%s' "$torch_line" > "$out/torch_ddpg_step.txt"
/usr/bin/python3 "$root/deploy/bench_summary.py" "$out"
