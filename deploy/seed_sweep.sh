#!/usr/bin/env bash
# How robust is a configuration across training seeds? Trains it in one
# process (airdrop-train: no DDS, deterministic per seed, seconds per run)
# for seeds S..S+N-1 (default 1..6), two at a time, and prints per seed the Monte-Carlo wins out
# of 1000, the mean and the lowest training win rate (last 100 episodes)
# after the first sixth of the budget (a collapse shows as a low minimum),
# and the mean |a_t - a_(t-1)| of the tested policy (chatter), then the
# medians. Extra arguments go to airdrop-train (e.g. --set agent.twin_critics=true).
#
# Usage: deploy/seed_sweep.sh [--task turn_round|guidance|drop] [--seeds N] [--first-seed S]
#                             [--out DIR] [--no-build] [airdrop-train flags...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
task=guidance seeds=6 first=1 out="$root/runs/seed_sweep" build=1
args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --task) task="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --first-seed) first="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$1"); shift ;;
  esac
done
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "seed_sweep.sh: --seeds must be a positive integer (got '$seeds')" >&2; exit 2; }
[[ "$first" =~ ^[0-9]+$ ]] || { echo "seed_sweep.sh: --first-seed must be a non-negative integer (got '$first')" >&2; exit 2; }
[[ $task == turn_round || $task == guidance || $task == drop ]] || { echo "seed_sweep.sh: --task must be turn_round, guidance or drop (got '$task')" >&2; exit 2; }
if (( build )); then
  "$root/deploy/install_deps.sh"
  "$root/deploy/build.sh" release
fi
train="${AIRDROP_BIN:-$root/build/release}/learner/airdrop-train"
rm -rf "$out" && mkdir -p "$out"
# Check the flags once, so a typo fails with airdrop-train's message, not N times.
"$train" --task "$task" --episodes 1 --quiet --out "$out/check" "${args[@]}" >/dev/null || exit 2
rm -rf "$out/check"
pids=()
for ((s = first; s < first + seeds; s++)); do
  "$train" --task "$task" --seed "$s" --quiet --out "$out/s$s" "${args[@]}" >"$out/s$s.log" 2>&1 &
  pids+=($!)
  if (( ${#pids[@]} >= 2 )); then wait "${pids[0]}" || { echo "seed_sweep.sh: seed run failed, see $out/s*.log" >&2; exit 1; }; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p" || { echo "seed_sweep.sh: seed run failed, see $out/s*.log" >&2; exit 1; }; done
python3 - "$out" "$seeds" "$first" <<'PY'
import csv, json, statistics, sys
out, n, first = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rows = []
for s in range(first, first + n):
    d = f"{out}/s{s}"
    r = json.load(open(f"{d}/report.json"))
    m = list(csv.DictReader(open(f"{d}/metrics.csv")))
    skip = r["episodes"] // 6
    w = [float(x["win_rate_recent"]) for x in m if int(x["episode"]) >= skip] or [0.0]
    rows.append((s, r["eval"]["wins"], statistics.fmean(w), min(w), r["eval"]["mean_abs_action_change"], r["policy"]))
print(f"{'seed':>4} {'MC wins':>8} {'train mean':>10} {'train min':>9} {'chatter':>7}  tested policy")
for s, wins, mean, lo, ch, pol in rows:
    print(f"{s:>4} {wins:>8} {mean:>10.3f} {lo:>9.2f} {ch:>7.3f}  {pol}")
med = lambda i: statistics.median(r[i] for r in rows)
print(f"median {med(1):>6.0f} {med(2):>10.3f} {med(3):>9.2f} {med(4):>7.3f}")
print(f"mean MC win rate {statistics.fmean(r[1] for r in rows) / 10:.1f} %; seeds below 95 %: "
      f"{sum(r[1] < 950 for r in rows)}/{n}; seeds whose training collapsed (min < 0.5): {sum(r[3] < 0.5 for r in rows)}/{n}")
PY
