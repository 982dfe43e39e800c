#!/usr/bin/env bash
# Launches a local airdrop cluster: one replay service, one learner and N
# actors as separate processes on one DDS domain; shows progress; at the
# episode budget stops everything, runs the 1000-episode Monte-Carlo test and
# writes DIR/report.json. Ctrl-C / SIGTERM stops every process it started.
#
# Usage: deploy/run_local.sh [--task turn_round|guidance] [--actors N]
#          [--replay per|uniform] [--seed S] [--episodes M] [--domain D]
#          [--out DIR] [--config FILE] [--set FIELD=VALUE ...] [--no-build]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

task=guidance actors=2 replay=per seed=1 episodes="" domain=0 out="" config="" build=1
sets=()
usage() { sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "run_local.sh: $*" >&2; exit 2; }
need() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --task) need "$@"; task="$2"; shift 2 ;;
    --actors) need "$@"; actors="$2"; shift 2 ;;
    --replay) need "$@"; replay="$2"; shift 2 ;;
    --seed) need "$@"; seed="$2"; shift 2 ;;
    --episodes) need "$@"; episodes="$2"; shift 2 ;;
    --domain) need "$@"; domain="$2"; shift 2 ;;
    --out) need "$@"; out="$2"; shift 2 ;;
    --config) need "$@"; config="$2"; shift 2 ;;
    --set) need "$@"; sets+=("--set" "$2"); shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown flag $1 (see --help)" ;;
  esac
done
[[ "$task" == turn_round || "$task" == guidance ]] || die "--task must be turn_round or guidance, got '$task'"
[[ "$actors" =~ ^[0-9]+$ ]] && (( actors >= 1 && actors <= 64 )) || die "--actors must be an integer in [1, 64], got '$actors'"
[[ "$replay" == per || "$replay" == uniform ]] || die "--replay must be per or uniform, got '$replay'"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed must be a non-negative integer, got '$seed'"
[[ -z "$episodes" || "$episodes" =~ ^[1-9][0-9]*$ ]] || die "--episodes must be a positive integer, got '$episodes'"
[[ "$domain" =~ ^[0-9]+$ ]] && (( domain <= 232 )) || die "--domain must be an integer in [0, 232], got '$domain'"
[[ -z "$config" || -f "$config" ]] || die "--config file '$config' does not exist"
out="${out:-runs/${task}-${replay}-a${actors}-s${seed}}"

if (( build )); then
  "$root/deploy/install_deps.sh"
  "$root/deploy/build.sh" release
fi
bin="${AIRDROP_BIN:-$root/build/release}"
for b in actor/airdrop-actor replay/airdrop-replay learner/airdrop-learner learner/airdrop-eval; do
  [[ -x "$bin/$b" ]] || die "missing $bin/$b: build first (drop --no-build)"
done

mkdir -p "$out/logs"
rm -f "$out"/*.json
run_args=(--task "$task" --replay "$replay" --seed "$seed")
[[ -n "$episodes" ]] && run_args+=(--episodes "$episodes")
[[ -n "$config" ]] && run_args+=(--config "$config")
run_args+=("${sets[@]+"${sets[@]}"}")
# Validate the configuration once, before starting anything.
"$bin/learner/airdrop-eval" --baseline proportional --eval-episodes 1 "${run_args[@]}" >/dev/null \
  || die "invalid configuration"
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/qos/airdrop_qos.xml}"

pids=()
cleanup() {
  local code=$?
  trap - INT TERM EXIT
  for p in "${pids[@]+"${pids[@]}"}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]+"${pids[@]}"}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
  exit "$code"
}
trap 'echo "run_local.sh: interrupted, stopping the cluster" >&2; exit 130' INT TERM
trap cleanup EXIT

echo "airdrop: task=$task replay=$replay actors=$actors seed=$seed domain=$domain out=$out"
start=$(date +%s.%N)
"$bin/replay/airdrop-replay" --domain "$domain" --out "$out" "${run_args[@]}" >"$out/logs/replay.log" 2>&1 &
pids+=($!)
# Process substitution (not a pipe) so that $! is the learner itself.
"$bin/learner/airdrop-learner" --domain "$domain" --out "$out" "${run_args[@]}" 2>"$out/logs/learner.err" \
  > >(tee "$out/logs/learner.log") &
learner_pid=$!
pids+=($learner_pid)
actor_pids=()
for ((i = 0; i < actors; i++)); do
  "$bin/actor/airdrop-actor" --domain "$domain" --index "$i" --out "$out" "${run_args[@]}" \
    >"$out/logs/actor-$i.log" 2>&1 &
  actor_pids+=($!)
  pids+=($!)
done

status=0
wait "$learner_pid" || status=$?
for p in "${actor_pids[@]}"; do wait "$p" || status=$?; done
wait "${pids[0]}" || status=$?
pids=()
end=$(date +%s.%N)
wall=$(echo "$end - $start" | bc 2>/dev/null || awk "BEGIN {print $end - $start}")
if (( status != 0 )); then
  echo "run_local.sh: a process failed (exit $status); logs in $out/logs" >&2
  tail -n 5 "$out"/logs/*.log "$out"/logs/*.err >&2 || true
  exit 1
fi
"$bin/learner/airdrop-eval" --policy "$out/policy.pb" --run-dir "$out" --wall-seconds "$wall" \
  --trace-csv "$out/trajectories.csv"
if command -v gnuplot >/dev/null; then
  gnuplot -e "run='$out'; task='$task'" "$root/deploy/plots/run.gp" 2>"$out/logs/gnuplot.log" \
    && echo "figures: $out/curves.png $out/trajectories.png $out/parameters.png"
fi
echo "report: $out/report.json"
