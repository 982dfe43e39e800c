#!/usr/bin/env bash
# Fault drill: runs the same local cluster once without faults and once per
# fault, side by side, and prints what each cost. Faults, each half-way
# through the episode budget (by the learner's progress line):
#   kill-actor, kill-replay, kill-learner   kill -9 of one process (run_local.sh restarts it)
#   stop-learner, stop-replay, stop-actor   SIGSTOP for 25 s, then SIGCONT
#   kill-all                                kill -9 of run_local.sh and every process,
#                                           then deploy/run_local.sh --resume DIR
# For each: exit code, MC win rate, wall time (and its excess over the
# unfaulted run; for kill-all the resumed part alone), restarts, resumes,
# transitions dropped, whether sent == received + dropped, and how long the
# other processes took to notice (first "waiting for" / "restarted" log line
# after the fault). Results: DIR/drill.md (default runs/fault-drill).
#
# Usage: deploy/fault_drill.sh [--task guidance|turn_round|drop] [--faults a,b,...]
#          [--out DIR] [--domain D] [--set FIELD=VALUE ...]
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
task=guidance out=runs/fault-drill domain=60 pause=25
faults=kill-actor,kill-replay,kill-learner,stop-learner,stop-replay,stop-actor,kill-all
sets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --task) task="$2"; shift 2 ;;
    --faults) faults="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fault_drill.sh: unknown flag $1" >&2; exit 2 ;;
  esac
done
"$root/deploy/install_deps.sh" && "$root/deploy/build.sh" release || exit 1
mkdir -p "$out"
budget=$([[ $task == turn_round ]] && echo 1000 || echo 6000)  # the paper's M (spec §4); drop as guidance
for s in "${sets[@]+"${sets[@]}"}"; do
  [[ "$s" =~ ^schedule\.episodes=([0-9]+)$ ]] && budget=${BASH_REMATCH[1]}
done
half=$((budget / 2))

# Epoch seconds (with fraction) of a "[YYYY-MM-DD HH:MM:SS.mmm]" log line.
log_time() { date -d "$(sed -E 's/^\[([^]]+)\].*/\1/' <<<"$1")" +%s.%N; }
# Waits until the learner's progress line shows at least N episodes.
wait_episodes() {  # dir n
  local n
  for _ in $(seq 3000); do
    n=$(grep -o 'episodes *[0-9]*/' "$1/logs/learner.log" 2>/dev/null | tail -1 | grep -o '[0-9]*' || true)
    [[ -n "$n" ]] && (( n >= $2 )) && return 0
    sleep 0.1
  done
  return 1
}
pid_of() {  # dir process-name
  case "$2" in
    replay) pgrep -f -- "airdrop-replay .*--out $1 " | head -1 ;;
    learner) pgrep -f -- "airdrop-learner .*--out $1 " | head -1 ;;
    actor-*) pgrep -f -- "airdrop-actor .*--out $1 .*--index ${2#actor-} " | head -1 ;;
  esac
}
field() { python3 -c "import json,sys; r=json.load(open('$1')); print(eval(sys.argv[1]))" "$2" 2>/dev/null || echo "-"; }

run() {  # name fault
  local name=$1 fault=$2 dir="$out/$1" t0 t1 fault_at="" code detect="-" p
  rm -rf "$dir"
  t0=$(date +%s.%N)
  "$root/deploy/run_local.sh" --no-build --task "$task" --domain "$domain" --out "$dir" \
    "${sets[@]+"${sets[@]}"}" >"$out/$name.log" 2>&1 &
  local launcher=$!
  if [[ "$fault" != none ]]; then
    wait_episodes "$dir" "$half" || echo "$name: never reached $half episodes" >&2
    case "$fault" in
      kill-*) target=${fault#kill-}; [[ $target == actor ]] && target=actor-0 ;;
      stop-*) target=${fault#stop-}; [[ $target == actor ]] && target=actor-0 ;;
    esac
    if [[ "$fault" == kill-all ]]; then
      fault_at=$(date +%s.%N)
      kill -9 $launcher $(pgrep -f -- "--out $dir ") 2>/dev/null
      wait $launcher 2>/dev/null
      t0=$(date +%s.%N)
      "$root/deploy/run_local.sh" --no-build --resume "$dir" >>"$out/$name.log" 2>&1 &
      launcher=$!
    else
      p=$(pid_of "$dir" "$target")
      fault_at=$(date +%s.%N)
      if [[ "$fault" == kill-* ]]; then
        kill -9 "$p"
      else
        kill -STOP "$p"; sleep "$pause"; kill -CONT "$p"
      fi
    fi
  fi
  wait $launcher; code=$?
  t1=$(date +%s.%N)
  if [[ -n "$fault_at" && "$fault" != kill-all ]]; then
    local line first=""
    while read -r line; do
      local t; t=$(log_time "$line")
      if awk "BEGIN {exit !($t >= $fault_at)}"; then first=$t; break; fi
    done < <(grep -h "waiting for .*(no heartbeat)\|restarted (" "$dir"/logs/*.log "$dir"/logs/*.err 2>/dev/null | sort)
    [[ -n "$first" ]] && detect=$(awk "BEGIN {printf \"%.1f s\", $first - $fault_at}")
  fi
  local wall; wall=$(awk "BEGIN {printf \"%.1f\", $t1 - $t0}")
  echo "$name|$code|$wall|$detect"
}

declare -A result
echo "fault drill: task $task, budget $budget episodes, faults at episode $half; logs in $out" >&2
result[none]=$(run unfaulted none)
base_wall=$(cut -d'|' -f3 <<<"${result[none]}")
IFS=, read -ra list <<<"$faults"
for f in "${list[@]}"; do result[$f]=$(run "$f" "$f"); echo "  $f done" >&2; done

{
  echo "| run | exit | MC win rate | wall | vs unfaulted | noticed after | restarts | resumes | dropped | accounted |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  for f in none "${list[@]}"; do
    IFS='|' read -r name code wall detect <<<"${result[$f]}"
    rep="$out/$name/report.json"
    win=$(field "$rep" "'%.1f %%' % (100 * r['eval']['win_rate'])")
    restarts=$(field "$rep" "', '.join(f'{k} {v}' for k, v in r['restarts'].items() if v) or '0'")
    resumes=$(field "$rep" "r['resumes']")
    dropped=$(field "$rep" "r['transitions']['dropped']")
    acc=$(field "$rep" "'yes' if r['transitions_accounted'] else 'no'")
    extra=$(awk "BEGIN {printf \"%+.1f s\", $wall - $base_wall}")
    [[ $f == none ]] && extra="" && name="no fault"
    wall_text="$wall s"
    if [[ $f == kill-all ]]; then
      wall_text="$wall s (resumed part)"
      extra=$(awk "BEGIN {printf \"%.0f %%\", 100 * $wall / $base_wall}")
    fi
    echo "| $name | $code | $win | $wall_text | $extra | $detect | $restarts | $resumes | $dropped | $acc |"
  done
} | tee "$out/drill.md"
