#!/usr/bin/env bash
# Measures the cluster's capacity on this machine, side by side in one run
# (alternating, so a noisy machine hurts both alike), and prints the table
# docs/scaling.md is built from:
#   1. wall of the in-process trainer (airdrop-train, one core) and of the
#      cluster (run_local.sh, --actors N) for the same configuration: the
#      paper's algorithm (agent.twin_critics=false), guidance, seed 3;
#   2. the learner's utilisation (time in DDPG updates / its wall, from
#      report.json) and its update rate fed over DDS against its own pure
#      update rate (update_seconds / updates) and the standalone benchmark;
#   3. the replay's lossless ingest ceiling: actors flat out, the learner
#      idle (replay.learn_every so large it never samples), transitions
#      stored per second of wall and per CPU-second of the replay;
#   4. the actors' env steps per CPU-second.
# Every figure is a median over --rounds; all runs' report.json are kept in
# --out.
#
# Usage: deploy/bench_cluster.sh [--rounds N] [--actors N] [--sweep 1,2,4,8]
#          [--out DIR] [--no-build] [--transport shm+udp|udp]
#   --sweep  also runs the cluster with each actor count (one run each) for
#            the capacity model's check.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds=3 actors=2 sweep="" out="" build=1 transport=""
die() { echo "bench_cluster.sh: $*" >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --actors) actors="$2"; shift 2 ;;
    --sweep) sweep="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --transport) transport="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown flag $1 (see --help)" ;;
  esac
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || die "--rounds must be a positive integer"
[[ "$actors" =~ ^[1-9][0-9]*$ ]] || die "--actors must be a positive integer"
out="${out:-$root/runs/bench_cluster}"
if (( build )); then
  "$root/deploy/install_deps.sh"
  "$root/deploy/build.sh" release
fi
bin="${AIRDROP_BIN:-$root/build/release}"
mkdir -p "$out"
domain=$(( 150 + RANDOM % 50 ))
cfg=(--task guidance --seed 3 --set agent.twin_critics=false)
net=(); [[ -n "$transport" ]] && net=(--transport "$transport")

inproc() {  # dir
  local dir=$1 t0 t1
  rm -rf "$dir"
  t0=$(date +%s.%N)
  "$bin/learner/airdrop-train" "${cfg[@]}" --out "$dir" > "$dir.log" 2>&1 || { echo "in-process run failed: $dir.log" >&2; exit 1; }
  t1=$(date +%s.%N)
  echo "{\"wall_seconds\": $(echo "$t1 - $t0" | bc)}" > "$dir/bench_wall.json"
}
cluster() {  # dir actors [--set ...]
  local dir=$1 n=$2; shift 2
  rm -rf "$dir"
  AIRDROP_BIN="$bin" "$root/deploy/run_local.sh" --no-build "${cfg[@]}" "$@" "${net[@]+"${net[@]}"}" --actors "$n" \
    --domain "$domain" --out "$dir" > "$dir.log" 2>&1 || { echo "cluster run failed: $dir.log" >&2; exit 1; }
}

for ((r = 1; r <= rounds; r++)); do
  echo "bench_cluster.sh: round $r/$rounds" >&2
  inproc "$out/inproc-$r"
  cluster "$out/cluster-$r" "$actors"
  # Ingest ceiling: the learner never samples (one update per 10^9 steps),
  # so nothing holds the actors back; 1500 episodes.
  cluster "$out/ingest-$r" "$actors" --episodes 1500 --set replay.learn_every=1000000000 \
    --set agent.policy_delay=1
done
if [[ -n "$sweep" ]]; then
  IFS=, read -r -a counts <<< "$sweep"
  for n in "${counts[@]}"; do
    echo "bench_cluster.sh: sweep, $n actors" >&2
    cluster "$out/sweep-a$n" "$n"
  done
fi
# Standalone update rate of the same update (paper algorithm, guidance, batch 64).
standalone_us=""
if [[ -x "$bin/tests/bench/core_bench" ]]; then
  "$bin/tests/bench/core_bench" --benchmark_filter='BM_DdpgUpdate/guidance:1/batch:64$' --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true --benchmark_out="$out/core_bench.json" --benchmark_out_format=json >/dev/null
  standalone_us=$(python3 -c "
import json
b = [x for x in json.load(open('$out/core_bench.json'))['benchmarks'] if x.get('aggregate_name') == 'median']
print(b[0]['us_per_update'] if b else '')")
fi
python3 - "$out" "$rounds" "$actors" "$standalone_us" "$sweep" <<'EOF'
import json, statistics, sys, os
out, rounds, actors, standalone, sweep = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
med = statistics.median
def rep(d):
    return json.load(open(os.path.join(out, d, 'report.json')))
rows = []
inproc = [json.load(open(os.path.join(out, f'inproc-{r}', 'bench_wall.json')))['wall_seconds'] for r in range(1, rounds + 1)]
cl = [rep(f'cluster-{r}') for r in range(1, rounds + 1)]
ing = [rep(f'ingest-{r}') for r in range(1, rounds + 1)]
def cpu(r, role): return r.get('cpu_seconds', {}).get(role, float('nan'))
ratio = med([c['wall_seconds'] / w for c, w in zip(cl, inproc)])
res = {
  'inproc_wall_s': med(inproc),
  'cluster_wall_s': med([c['wall_seconds'] for c in cl]),
  'cluster_over_inproc': ratio,
  'cluster_win_rate': med([c['eval']['win_rate'] for c in cl]),
  'cluster_lossless': all(c['transitions']['dropped'] == 0 and c['transitions_accounted'] for c in cl + ing),
  'learner_utilisation': med([c['learner_utilisation'] for c in cl]),
  'learner_updates_per_s_over_dds': med([c['learner_updates'] / max(1e-9, c['wall_seconds']) for c in cl]),
  'learner_pure_us_per_update': med([1e6 * c['learner_update_seconds'] / max(1, c['learner_updates']) for c in cl]),
  'cluster_cpu_s': med([sum(c['cpu_seconds'].values()) for c in cl]),
  'actor_env_steps_per_cpu_s': med([c['env_steps'] / max(1e-9, cpu(c, 'actor')) for c in cl]),
  'replay_ingest_per_s': med([i['transitions']['received'] / max(1e-9, i['wall_seconds']) for i in ing]),
  'replay_ingest_per_cpu_s': med([i['transitions']['received'] / max(1e-9, cpu(i, 'replay')) for i in ing]),
}
if standalone:
    res['standalone_us_per_update'] = float(standalone)
    res['standalone_updates_per_s'] = 1e6 / float(standalone)
if sweep:
    res['sweep'] = {}
    for n in sweep.split(','):
        s = rep(f'sweep-a{n}')
        res['sweep'][n] = {'wall_s': s['wall_seconds'], 'win_rate': s['eval']['win_rate'],
                           'learner_utilisation': s['learner_utilisation'], 'env_steps': s['env_steps'],
                           'updates': s['learner_updates'], 'cpu_s': s['cpu_seconds'],
                           'lossless': s['transitions']['dropped'] == 0 and s['transitions_accounted']}
json.dump(res, open(os.path.join(out, 'bench_cluster.json'), 'w'), indent=2)
print(f"in-process (airdrop-train, paper guidance, seed 3): {res['inproc_wall_s']:.1f} s wall (median of {rounds})")
print(f"cluster ({actors} actors):                           {res['cluster_wall_s']:.1f} s wall, "
      f"{res['cluster_over_inproc']:.2f}x in-process, win rate {100*res['cluster_win_rate']:.1f} %, "
      f"{res['cluster_cpu_s']:.1f} CPU-s")
print(f"learner utilisation (update time / wall):        {100*res['learner_utilisation']:.0f} %")
print(f"learner updates/s fed over DDS:                   {res['learner_updates_per_s_over_dds']:.0f} "
      f"(its updates alone: {res['learner_pure_us_per_update']:.0f} us each"
      + (f"; standalone benchmark {res['standalone_us_per_update']:.0f} us)" if standalone else ")"))
print(f"actor env steps per CPU-second:                   {res['actor_env_steps_per_cpu_s']:.0f}")
print(f"replay ingest, learner idle:                      {res['replay_ingest_per_s']:.0f} transitions/s wall, "
      f"{res['replay_ingest_per_cpu_s']:.0f} per replay CPU-second; lossless: {res['cluster_lossless']}")
for n, s in res.get('sweep', {}).items():
    print(f"sweep {n} actors: {s['wall_s']:.1f} s, win {100*s['win_rate']:.1f} %, utilisation "
          f"{100*s['learner_utilisation']:.0f} %, lossless {s['lossless']}")
print(f"json: {os.path.join(out, 'bench_cluster.json')}")
EOF
