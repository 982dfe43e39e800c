#!/usr/bin/env bash
# The paper's comparison and the ablations on the local cluster (SPEC 4-5):
#   main:    both tasks x {UER, PER} x seeds, 2 actors, the paper's schedule
#   reward:  both tasks x seeds with reward.mode=paper (PER); pbrs = main PER
#   actors:  both tasks x {1, 4, 8} actors x seeds (PER); 2 actors = main PER
#   td3:     both tasks x seeds with TD3's twin critics, target smoothing and
#            delayed actor updates (PER), an improvement beside the paper's
#   twin:    both tasks x seeds, PER with TD3's twin critics only
#   best:    both tasks x seeds, PER, testing the best validated policy
#            (schedule.keep_best_policy) instead of the last one
#   default: both tasks x seeds, the default configuration (what
#            deploy/run_local.sh trains: twin critics for guidance, best
#            validated policy), PER
#   smooth:  guidance x seeds, PER, with a small control-effort cost
#            (reward.w_smoothness=0.002) against the bang-bang chatter
#   caps:    guidance x seeds, the default configuration plus a temporal
#            smoothness term in the actor step (agent.policy_smoothness=0.01)
# Every run validates its policy every 50 (turn round) / 100 (guidance)
# episodes on validation seeds, for the time-to-96.8 % figure. Except in
# `best`, `default` and `caps`, validation only logs: the tested policy is
# the final one, as in the paper (schedule.keep_best_policy=false).
# Each run is followed by the 1000-episode Monte-Carlo test on evaluation
# seed 990000, which training never uses. Runs already finished (their
# report.json exists) are skipped, so an interrupted run resumes. At the end
# the tables (results.md) and figures (*.png) are written into DIR.
#
# Usage: deploy/experiments.sh [--seeds N] [--out DIR] [--parts main,reward,...] [--tasks turn_round,guidance] [--no-build]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seeds=5 out="$root/runs/experiments" parts="main,reward,actors,td3,twin,best,default,smooth,caps" build=1
tasks="turn_round,guidance"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --parts) parts="$2"; shift 2 ;;
    --tasks) tasks="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "experiments.sh: unknown flag $1" >&2; exit 2 ;;
  esac
done
for t in ${tasks//,/ }; do [[ $t == turn_round || $t == guidance ]] || { echo "experiments.sh: unknown task $t in --tasks" >&2; exit 2; }; done
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "experiments.sh: --seeds must be a positive integer" >&2; exit 2; }
if (( build )); then
  "$root/deploy/install_deps.sh"
  "$root/deploy/build.sh" release
fi
bin="${AIRDROP_BIN:-$root/build/release}"
mkdir -p "$out"

# The list of runs: name|task|replay|actors|extra --set flags
runs=()
for task in ${tasks//,/ }; do
  if [[ ",$parts," == *",main,"* ]]; then
    for replay in uniform per; do
      for ((s = 1; s <= seeds; s++)); do runs+=("main/$task-$replay-s$s|$task|$replay|2|"); done
    done
  fi
  if [[ ",$parts," == *",reward,"* ]]; then
    # The paper's shaping: Eq. 15 (turn round: w_h h + w_m m), Eq. 16 (guidance: w_d q + w_m m).
    extra="--set reward.mode=paper"
    [[ $task == guidance ]] && extra+=" --set reward.w_heading=0"
    for ((s = 1; s <= seeds; s++)); do runs+=("reward/$task-paper-s$s|$task|per|2|$extra"); done
  fi
  if [[ ",$parts," == *",td3,"* ]]; then
    extra="--set agent.twin_critics=true --set agent.target_noise=0.2 --set agent.policy_delay=2"
    for ((s = 1; s <= seeds; s++)); do runs+=("td3/$task-td3-s$s|$task|per|2|$extra"); done
  fi
  if [[ ",$parts," == *",twin,"* ]]; then
    for ((s = 1; s <= seeds; s++)); do runs+=("twin/$task-twin-s$s|$task|per|2|--set agent.twin_critics=true"); done
  fi
  if [[ ",$parts," == *",default,"* ]]; then
    for ((s = 1; s <= seeds; s++)); do runs+=("default/$task-default-s$s|$task|per|2|"); done
  fi
  if [[ ",$parts," == *",best,"* ]]; then
    for ((s = 1; s <= seeds; s++)); do runs+=("best/$task-best-s$s|$task|per|2|--set schedule.keep_best_policy=true"); done
  fi
  if [[ ",$parts," == *",caps,"* && $task == guidance ]]; then
    for ((s = 1; s <= seeds; s++)); do runs+=("caps/$task-caps-s$s|$task|per|2|--set agent.policy_smoothness=0.01"); done
  fi
  if [[ ",$parts," == *",smooth,"* && $task == guidance ]]; then
    for ((s = 1; s <= seeds; s++)); do runs+=("smooth/$task-smooth-s$s|$task|per|2|--set reward.w_smoothness=0.002"); done
  fi
  if [[ ",$parts," == *",actors,"* ]]; then
    for a in 1 4 8; do
      for ((s = 1; s <= seeds; s++)); do runs+=("actors/$task-a$a-s$s|$task|per|$a|"); done
    done
  fi
done

total=${#runs[@]} k=0 failures=0
for r in "${runs[@]}"; do
  IFS='|' read -r name task replay actors extra <<<"$r"
  k=$((k + 1))
  dir="$out/$name"
  if [[ -f "$dir/report.json" ]]; then
    echo "[$k/$total] $name: done already"
    continue
  fi
  seed="${name##*-s}"
  domain=$((150 + k % 80))
  every=100
  [[ $task == turn_round ]] && every=50
  extra+=" --set schedule.validate_every_episodes=$every"
  # Every part but `default` starts from the paper's PER-DDPG (final
  # policy, one critic) and changes only what it names.
  case "$name" in
    default/* | caps/*) ;;
    best/*) extra+=" --set agent.twin_critics=false" ;;
    td3/* | twin/*) extra+=" --set schedule.keep_best_policy=false" ;;
    *) extra+=" --set schedule.keep_best_policy=false --set agent.twin_critics=false" ;;
  esac
  echo "[$k/$total] $name: training ($task, $replay, $actors actors, seed $seed)"
  # shellcheck disable=SC2086
  if AIRDROP_BIN="$bin" "$root/deploy/run_local.sh" --no-build --task "$task" --replay "$replay" \
      --actors "$actors" --seed "$seed" --domain "$domain" --out "$dir" $extra >"$out/.last.log" 2>&1; then
    grep -E "^Monte-Carlo" "$out/.last.log" | sed "s#^#[$k/$total] $name: #" || true
  else
    failures=$((failures + 1))
    echo "[$k/$total] $name: FAILED (log: $dir/logs, $out/.last.log)"
    cp "$out/.last.log" "$dir.failed.log" 2>/dev/null || true
  fi
done

for task in turn_round guidance; do
  "$bin/learner/airdrop-eval" --baseline proportional --task "$task" --json >"$out/baseline-$task.json"
done
python3 "$root/deploy/experiments_summary.py" "$out"
if command -v gnuplot >/dev/null; then
  gnuplot -e "dir='$out'" "$root/deploy/plots/experiments.gp"
fi
echo "results: $out/results.md; figures: $out/*.png; $failures failed run(s)"
exit $(( failures > 0 ))
