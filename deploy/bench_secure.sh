#!/usr/bin/env bash
# Secure mode's cost, measured side by side: alternates plain and --secure
# runs of the same configuration (run_local.sh, 2 actors) and prints each
# run's wall time (report.json wall_seconds: training, without the
# Monte-Carlo test) and win rate, the medians and the secure / plain ratio of
# the medians. The machine is noisy: compare only within one invocation.
# Usage: deploy/bench_secure.sh [--tasks "turn_round guidance"] [--rounds N]
#                               [--out DIR] [--domain D] [--no-build]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tasks="turn_round guidance" rounds=3 out="runs/bench-secure" domain=61 build=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --tasks) tasks="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_secure.sh: unknown flag $1" >&2; exit 2 ;;
  esac
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "bench_secure.sh: --rounds must be a positive integer" >&2; exit 2; }
if (( build )); then "$root/deploy/install_deps.sh"; "$root/deploy/build.sh" release; fi
mkdir -p "$out"
summary="$out/summary.md"
{
  echo "| task | mode | wall s (each round) | median wall s | win rates |"
  echo "|---|---|---|---|---|"
} > "$summary.tmp"
for task in $tasks; do
  declare -A walls=() wins=()
  for ((r = 1; r <= rounds; r++)); do
    for mode in plain secure; do
      dir="$out/$task-$mode-$r"
      flags=(--no-build --task "$task" --domain "$domain" --out "$dir")
      [[ $mode == secure ]] && flags+=(--secure)
      "$root/deploy/run_local.sh" "${flags[@]}" > "$dir.log" 2>&1 || { echo "run failed: $dir.log" >&2; exit 1; }
      read -r w p < <(python3 -c "import json,sys; r=json.load(open('$dir/report.json')); print(r['wall_seconds'], r['eval']['win_rate'])")
      walls[$mode]+="$w " wins[$mode]+="$p "
      echo "$task $mode round $r: wall $w s, win rate $p"
    done
  done
  for mode in plain secure; do
    med=$(python3 -c "import statistics; print(round(statistics.median([float(x) for x in '${walls[$mode]}'.split()]), 2))")
    declare "med_$mode=$med"
    echo "| $task | $mode | ${walls[$mode]} | $med | ${wins[$mode]} |" >> "$summary.tmp"
  done
  ratio=$(python3 -c "print(round($med_secure / $med_plain, 2))")
  echo "| $task | secure / plain | | **$ratio** | |" >> "$summary.tmp"
  unset walls wins
done
mv "$summary.tmp" "$summary"
cat "$summary"
