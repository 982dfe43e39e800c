#!/usr/bin/env bash
# The paper's comparison and the ablations on the local cluster (spec §4-5),
# and the measurements of the drop task (spec §6):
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
#   robust:  guidance x seeds, the default configuration trained without
#            wind (the `default` part's runs, trained here if missing) and
#            with wind (robust/: env.wind_max_mps=15); every such policy and
#            the proportional controller are then tested at a fixed wind of
#            0, 5, 10 and 15 m/s (RUN/wind-W.json,
#            DIR/baseline-guidance-wind-W.json)
#   drop:    drop x seeds, the default configuration (as `default`, no extra
#            flag); the proportional controller and the Dubins planner are
#            tested on the same episodes
#            (DIR/baseline-drop-proportional.json, DIR/baseline-drop-dubins.json)
# "Both tasks" are those of --tasks among turn_round and guidance; only the
# `drop` part trains the drop task, and only if --tasks names it.
# Every run validates its policy every 50 (turn round) / 100 (guidance,
# drop) episodes on validation seeds, for the time-to-96.8 % figure. The
# tested policy is the best validated one in `best`, and in the parts that
# keep the default configuration (`default`, `caps`, `robust`, `drop`) if
# their task's default keeps it; elsewhere validation only logs and the
# tested policy is the final one, as in the paper
# (schedule.keep_best_policy=false).
# Each run is followed by the 1000-episode Monte-Carlo test on evaluation
# seed 990000, which training never uses; the baselines are tested on the
# same episodes. Runs already finished (their report.json exists) are
# skipped, so an interrupted run resumes. At the end the tables (results.md)
# and figures (*.png) are written into DIR.
#
# Usage: deploy/experiments.sh [--seeds N] [--out DIR] [--parts main,reward,...]
#          [--tasks turn_round,guidance,drop] [--episodes M] [--eval-episodes N]
#          [--no-build]
# Defaults: --seeds 5, --out runs/experiments, every part, --tasks
# turn_round,guidance (add drop for the drop part). --episodes M (every
# run's training budget instead of the task's schedule.episodes) and
# --eval-episodes N (every Monte-Carlo test, runs and baselines) are for
# short smoke tests: give such a run its own --out, as finished runs are
# not redone.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
all_parts="main,reward,actors,td3,twin,best,default,smooth,caps,robust,drop"
seeds=5 out="$root/runs/experiments" parts="$all_parts" build=1 parts_given=0
tasks="turn_round,guidance" episodes="" eval_episodes=""
die() { echo "experiments.sh: $*" >&2; exit 2; }
need() { [[ $# -ge 2 && -n "$2" && $2 != --* ]] || die "$1 needs a value (see --help)"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) need "$@"; seeds="$2"; shift 2 ;;
    --out) need "$@"; out="$2"; shift 2 ;;
    --parts) need "$@"; parts="$2"; parts_given=1; shift 2 ;;
    --tasks) need "$@"; tasks="$2"; shift 2 ;;
    --episodes) need "$@"; episodes="$2"; shift 2 ;;
    --eval-episodes) need "$@"; eval_episodes="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown flag $1 (see --help)" ;;
  esac
done
for t in ${tasks//,/ }; do
  [[ $t == turn_round || $t == guidance || $t == drop ]] || die "unknown task $t in --tasks (turn_round, guidance, drop)"
done
for p in ${parts//,/ }; do
  [[ ",$all_parts," == *",$p,"* ]] || die "unknown part $p in --parts ($all_parts)"
done
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || die "--seeds must be a positive integer, got '$seeds'"
[[ -z "$episodes" || "$episodes" =~ ^[1-9][0-9]*$ ]] || die "--episodes must be a positive integer, got '$episodes'"
[[ -z "$eval_episodes" || "$eval_episodes" =~ ^[1-9][0-9]*$ ]] || die "--eval-episodes must be a positive integer, got '$eval_episodes'"
has() { [[ ",$1," == *",$2,"* ]]; }  # has LIST ITEM
if (( parts_given )); then
  # A part asked for by name that no task of --tasks runs is most likely a
  # forgotten --tasks.
  if has "$parts" drop && ! has "$tasks" drop; then die "--parts drop needs drop in --tasks"; fi
  if has "$parts" robust && ! has "$tasks" guidance; then die "--parts robust needs guidance in --tasks"; fi
fi
if (( build )); then
  "$root/deploy/install_deps.sh"
  "$root/deploy/build.sh" release
fi
bin="${AIRDROP_BIN:-$root/build/release}"
[[ -x "$bin/learner/airdrop-eval" ]] || die "missing $bin/learner/airdrop-eval: build first (drop --no-build) or set AIRDROP_BIN"
mkdir -p "$out"
eval_flags=()
[[ -n "$eval_episodes" ]] && eval_flags=(--eval-episodes "$eval_episodes")
winds=(0 5 10 15)  # the robustness test's fixed wind speeds, m/s

# The list of runs: name|task|replay|actors|extra --set flags
runs=()
declare -A listed=()
add_run() { [[ -n "${listed[${1%%|*}]:-}" ]] || { listed[${1%%|*}]=1; runs+=("$1"); }; }
for task in ${tasks//,/ }; do
  if [[ $task == drop ]]; then
    if has "$parts" drop; then
      for ((s = 1; s <= seeds; s++)); do add_run "drop/drop-default-s$s|drop|per|2|"; done
    fi
    continue
  fi
  if [[ ",$parts," == *",main,"* ]]; then
    for replay in uniform per; do
      for ((s = 1; s <= seeds; s++)); do add_run "main/$task-$replay-s$s|$task|$replay|2|"; done
    done
  fi
  if [[ ",$parts," == *",reward,"* ]]; then
    # The paper's shaping: Eq. 15 (turn round: w_h h + w_m m), Eq. 16 (guidance: w_d q + w_m m).
    extra="--set reward.mode=paper"
    [[ $task == guidance ]] && extra+=" --set reward.w_heading=0"
    for ((s = 1; s <= seeds; s++)); do add_run "reward/$task-paper-s$s|$task|per|2|$extra"; done
  fi
  if [[ ",$parts," == *",td3,"* ]]; then
    extra="--set agent.twin_critics=true --set agent.target_noise=0.2 --set agent.policy_delay=2"
    for ((s = 1; s <= seeds; s++)); do add_run "td3/$task-td3-s$s|$task|per|2|$extra"; done
  fi
  if [[ ",$parts," == *",twin,"* ]]; then
    for ((s = 1; s <= seeds; s++)); do add_run "twin/$task-twin-s$s|$task|per|2|--set agent.twin_critics=true"; done
  fi
  if [[ ",$parts," == *",default,"* ]]; then
    for ((s = 1; s <= seeds; s++)); do add_run "default/$task-default-s$s|$task|per|2|"; done
  fi
  if [[ ",$parts," == *",best,"* ]]; then
    for ((s = 1; s <= seeds; s++)); do add_run "best/$task-best-s$s|$task|per|2|--set schedule.keep_best_policy=true"; done
  fi
  if [[ ",$parts," == *",caps,"* && $task == guidance ]]; then
    for ((s = 1; s <= seeds; s++)); do add_run "caps/$task-caps-s$s|$task|per|2|--set agent.policy_smoothness=0.01"; done
  fi
  if [[ ",$parts," == *",smooth,"* && $task == guidance ]]; then
    for ((s = 1; s <= seeds; s++)); do add_run "smooth/$task-smooth-s$s|$task|per|2|--set reward.w_smoothness=0.002"; done
  fi
  if [[ ",$parts," == *",actors,"* ]]; then
    for a in 1 4 8; do
      for ((s = 1; s <= seeds; s++)); do add_run "actors/$task-a$a-s$s|$task|per|$a|"; done
    done
  fi
  if [[ ",$parts," == *",robust,"* && $task == guidance ]]; then
    # Without wind: the `default` part's runs (the guidance default has no wind).
    for ((s = 1; s <= seeds; s++)); do
      add_run "default/$task-default-s$s|$task|per|2|"
      add_run "robust/$task-wind-s$s|$task|per|2|--set env.wind_max_mps=15"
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
  # Every part but `default`, `caps`, `robust` and `drop` starts from the
  # paper's PER-DDPG (final policy, one critic) and changes only what it names.
  case "$name" in
    default/* | caps/* | robust/* | drop/*) ;;
    best/*) extra+=" --set agent.twin_critics=false" ;;
    td3/* | twin/*) extra+=" --set schedule.keep_best_policy=false" ;;
    *) extra+=" --set schedule.keep_best_policy=false --set agent.twin_critics=false" ;;
  esac
  echo "[$k/$total] $name: training ($task, $replay, $actors actors, seed $seed)"
  [[ -n "$episodes" ]] && extra+=" --episodes $episodes"
  [[ -n "$eval_episodes" ]] && extra+=" --set eval.episodes=$eval_episodes"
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

# evaluate FILE FLAGS...: one airdrop-eval --json result into FILE (whole or not at all).
evaluate() {
  local file=$1
  shift
  if "$bin/learner/airdrop-eval" "$@" "${eval_flags[@]+"${eval_flags[@]}"}" --json >"$file.tmp" 2>"$out/.eval.err"; then
    mv "$file.tmp" "$file"
  else
    failures=$((failures + 1))
    echo "evaluation FAILED: airdrop-eval $* ($(tail -n 1 "$out/.eval.err"))"
    rm -f "$file.tmp"
  fi
}
for task in turn_round guidance; do
  evaluate "$out/baseline-$task.json" --baseline proportional --task "$task"
done
if has "$tasks" drop && has "$parts" drop; then
  for b in proportional dubins; do
    evaluate "$out/baseline-drop-$b.json" --baseline "$b" --task drop
  done
fi
if has "$tasks" guidance && has "$parts" robust; then
  # The robustness test: each policy at a fixed wind speed (uniform in [w, w]).
  for w in "${winds[@]}"; do
    evaluate "$out/baseline-guidance-wind-$w.json" --baseline proportional --task guidance \
      --set env.wind_min_mps="$w" --set env.wind_max_mps="$w"
  done
  for ((s = 1; s <= seeds; s++)); do
    for dir in "$out/default/guidance-default-s$s" "$out/robust/guidance-wind-s$s"; do
      if [[ ! -f "$dir/report.json" || ! -f "$dir/policy.pb" ]]; then
        echo "${dir#"$out"/}: not trained, no wind test"
        continue
      fi
      for w in "${winds[@]}"; do
        [[ -f "$dir/wind-$w.json" ]] && continue
        evaluate "$dir/wind-$w.json" --policy "$dir/policy.pb" --task guidance \
          --set env.wind_min_mps="$w" --set env.wind_max_mps="$w"
      done
      echo "${dir#"$out"/}: tested at wind ${winds[*]} m/s"
    done
  done
fi
python3 "$root/deploy/experiments_summary.py" "$out"
if command -v gnuplot >/dev/null; then
  gnuplot -e "dir='$out'" "$root/deploy/plots/experiments.gp" || echo "experiments.sh: gnuplot failed; the figures may be incomplete" >&2
fi
echo "results: $out/results.md; figures: $out/*.png; $failures failed run(s) or evaluation(s)"
exit $(( failures > 0 ))
