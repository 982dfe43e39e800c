#!/usr/bin/env bash
# Launches a local airdrop cluster: one replay service, one learner and N
# actors as separate processes on one DDS domain; shows progress; supervises
# them (a crashed process is restarted with backoff: the replay from its
# checkpoint, the learner resuming from its checkpoint, an actor as a new
# incarnation); at the episode budget stops everything, runs the
# 1000-episode Monte-Carlo test and writes DIR/report.json. Ctrl-C / SIGTERM
# stops every process it started; --resume DIR continues such a run later.
#
# Usage: deploy/run_local.sh [--task turn_round|guidance] [--actors N]
#          [--replay per|uniform] [--seed S] [--episodes M] [--domain D]
#          [--out DIR] [--config FILE] [--set FIELD=VALUE ...] [--no-build]
#          [--max-restarts N] [--peer-timeout SEC] [--run-id ID]
#          [--secure] [--security-dir DIR]
#        deploy/run_local.sh --resume DIR [--no-build] [--domain D]
# The run's processes share the DDS partition airdrop.<run id> (a new random
# id unless --run-id; kept by --resume) and ignore every sample from outside
# the run. --secure turns on DDS Security (deploy/security/make_security.sh
# makes the identities in --security-dir on first use).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

task=guidance actors=2 replay=per seed=1 episodes="" domain=0 out="" config="" build=1
max_restarts=5 peer_timeout=300 resume_dir="" run_id="" secure=0 security_dir=""
sets=()
usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "run_local.sh: $*" >&2; exit 2; }
need() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value"; }
parse() {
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
      --max-restarts) need "$@"; max_restarts="$2"; shift 2 ;;
      --peer-timeout) need "$@"; peer_timeout="$2"; shift 2 ;;
      --resume) need "$@"; resume_dir="$2"; shift 2 ;;
      --run-id) need "$@"; run_id="$2"; shift 2 ;;
      --secure) secure=1; shift ;;
      --security-dir) need "$@"; security_dir="$2"; secure=1; shift 2 ;;
      --no-build) build=0; shift ;;
      -h|--help) usage; exit 0 ;;
      *) die "unknown flag $1 (see --help)" ;;
    esac
  done
}
parse "$@"
if [[ -n "$resume_dir" ]]; then
  [[ -f "$resume_dir/run_local.args" ]] || die "--resume $resume_dir: no run_local.args there (not a run folder of run_local.sh)"
  # The run's own flags first, then this command line's (--no-build, --domain).
  mapfile -t saved < "$resume_dir/run_local.args"
  cli_build=$build cli_domain=$domain
  sets=()
  parse "${saved[@]}"
  build=$cli_build
  [[ " $* " == *" --domain "* ]] && domain=$cli_domain
  out="$resume_dir"
fi
[[ "$task" == turn_round || "$task" == guidance ]] || die "--task must be turn_round or guidance, got '$task'"
[[ "$actors" =~ ^[0-9]+$ ]] && (( actors >= 1 && actors <= 64 )) || die "--actors must be an integer in [1, 64], got '$actors'"
[[ "$replay" == per || "$replay" == uniform ]] || die "--replay must be per or uniform, got '$replay'"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed must be a non-negative integer, got '$seed'"
[[ -z "$episodes" || "$episodes" =~ ^[1-9][0-9]*$ ]] || die "--episodes must be a positive integer, got '$episodes'"
[[ "$domain" =~ ^[0-9]+$ ]] && (( domain <= 232 )) || die "--domain must be an integer in [0, 232], got '$domain'"
[[ "$max_restarts" =~ ^[0-9]+$ ]] || die "--max-restarts must be a non-negative integer, got '$max_restarts'"
[[ "$peer_timeout" =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--peer-timeout must be a positive number of seconds, got '$peer_timeout'"
[[ -z "$config" || -f "$config" ]] || die "--config file '$config' does not exist"
[[ -z "$run_id" || "$run_id" =~ ^[A-Za-z0-9_.-]{1,64}$ ]] || die "--run-id must be 1..64 characters of letters, digits, '_', '-', '.', got '$run_id'"
if [[ -z "$run_id" ]]; then
  run_id="r$(date +%Y%m%d-%H%M%S)-$(od -An -N4 -tx4 /dev/urandom | tr -d ' ')"
fi
out="${out:-runs/${task}-${replay}-a${actors}-s${seed}}"

if (( build )); then
  "$root/deploy/install_deps.sh"
  "$root/deploy/build.sh" release
fi
bin="${AIRDROP_BIN:-$root/build/release}"
for b in actor/airdrop-actor replay/airdrop-replay learner/airdrop-learner learner/airdrop-eval; do
  [[ -x "$bin/$b" ]] || die "missing $bin/$b: build first (drop --no-build)"
done

mkdir -p "$out/logs" || die "cannot create $out"
run_args=(--task "$task" --replay "$replay" --seed "$seed")
[[ -n "$episodes" ]] && run_args+=(--episodes "$episodes")
[[ -n "$config" ]] && run_args+=(--config "$config")
run_args+=("${sets[@]+"${sets[@]}"}")
# Validate the configuration once, before starting anything.
"$bin/learner/airdrop-eval" --baseline proportional --eval-episodes 1 "${run_args[@]}" >/dev/null \
  || die "invalid configuration"
resuming=0
if [[ -n "$resume_dir" ]]; then
  resuming=1
else
  rm -f "$out"/*.json "$out"/*.pb "$out"/*.pb.prev "$out"/metrics.csv "$out"/validation.csv
  # What --resume needs to relaunch the same run.
  saved=(--task "$task" --actors "$actors" --replay "$replay" --seed "$seed"
         --max-restarts "$max_restarts" --peer-timeout "$peer_timeout" --run-id "$run_id")
  if (( secure )); then
    saved+=(--secure)
    [[ -n "$security_dir" ]] && saved+=(--security-dir "$(cd "$security_dir" 2>/dev/null && pwd || echo "$security_dir")")
  fi
  [[ -n "$episodes" ]] && saved+=(--episodes "$episodes")
  [[ -n "$config" ]] && saved+=(--config "$(cd "$(dirname "$config")" && pwd)/$(basename "$config")")
  saved+=("${sets[@]+"${sets[@]}"}")
  printf '%s\n' "${saved[@]}" > "$out/run_local.args.tmp" && mv "$out/run_local.args.tmp" "$out/run_local.args" \
    || die "cannot write $out/run_local.args"
fi
rm -f "$out/report.json"
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/qos/airdrop_qos.xml}"
proc_args=(--domain "$domain" --out "$out" --peer-timeout "$peer_timeout" --run-id "$run_id")
if (( secure )); then
  security_dir="${security_dir:-${AIRDROP_SECURITY_DIR:-$root/deploy/security/pki}}"
  # Makes the CA, identities, governance and permissions on first use.
  "$root/deploy/security/make_security.sh" --out "$security_dir" >/dev/null \
    || die "cannot make the security files in $security_dir (deploy/security/make_security.sh)"
  proc_args+=(--security-dir "$security_dir")
fi

# ---- supervision -------------------------------------------------------
declare -A pid=() restarts=() next_start=() finished=()
names=(replay learner)
for ((i = 0; i < actors; i++)); do names+=("actor-$i"); done
for n in "${names[@]}"; do restarts[$n]=0; done

start_process() {  # name
  local n=$1 resume_flag=()
  case "$n" in
    replay)
      [[ -f "$out/replay-checkpoint.pb" || -f "$out/replay-checkpoint.pb.prev" ]] && resume_flag=(--resume)
      "$bin/replay/airdrop-replay" "${proc_args[@]}" "${resume_flag[@]+"${resume_flag[@]}"}" "${run_args[@]}" \
        >>"$out/logs/replay.log" 2>&1 &
      ;;
    learner)
      [[ -f "$out/checkpoint.pb" || -f "$out/checkpoint.pb.prev" ]] && resume_flag=(--resume)
      # Process substitution (not a pipe) so that $! is the learner itself.
      "$bin/learner/airdrop-learner" "${proc_args[@]}" "${resume_flag[@]+"${resume_flag[@]}"}" "${run_args[@]}" \
        2>>"$out/logs/learner.err" > >(tee -a "$out/logs/learner.log") &
      ;;
    actor-*)
      "$bin/actor/airdrop-actor" "${proc_args[@]}" --index "${n#actor-}" --restart "${restarts[$n]}" "${run_args[@]}" \
        >>"$out/logs/$n.log" 2>&1 &
      ;;
  esac
  pid[$n]=$!
}

stop_all() {
  local p
  for p in "${pid[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pid[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  pid=()
  "$root/deploy/shm_clean.sh" || true
}
cleanup() {
  local code=$?
  trap - INT TERM EXIT
  stop_all
  exit "$code"
}
trap 'echo "run_local.sh: interrupted, stopping the cluster (continue with: deploy/run_local.sh --resume $out)" >&2; exit 130' INT TERM
trap cleanup EXIT

echo "airdrop: task=$task replay=$replay actors=$actors seed=$seed domain=$domain run=$run_id$( ((secure)) && echo ' secure') out=$out$( ((resuming)) && echo ' (resuming)')"
start=$(date +%s.%N)
for n in "${names[@]}"; do start_process "$n"; done

failure=""
learner_done=0
while true; do
  sleep 0.2
  now=$(date +%s)
  for n in "${names[@]}"; do
    [[ -n "${finished[$n]:-}" ]] && continue
    if [[ -n "${pid[$n]:-}" ]]; then
      kill -0 "${pid[$n]}" 2>/dev/null && continue
      code=0
      wait "${pid[$n]}" || code=$?
      unset "pid[$n]"
      if (( code == 0 )); then
        finished[$n]=1
        [[ "$n" == learner ]] && learner_done=1
        continue
      fi
      if (( learner_done )); then
        finished[$n]=1  # the run is over; nothing to restart for
        continue
      fi
      case $code in
        2) failure="$n exited with a usage or configuration error (exit 2)"; break 2 ;;
        4) failure="$n gave up waiting for a peer (exit 4, --peer-timeout $peer_timeout)"; break 2 ;;
      esac
      if (( restarts[$n] >= max_restarts )); then
        failure="$n failed (exit $code) and was restarted $max_restarts times already (--max-restarts)"
        break 2
      fi
      restarts[$n]=$((restarts[$n] + 1))
      delay=$((1 << (restarts[$n] - 1)))
      (( delay > 16 )) && delay=16
      # 75: it was paused longer than the DDS lease and saved its state to
      # rejoin as a new participant (common/dds/peer_watch.h): at once.
      (( code == 75 )) && delay=0
      echo "run_local.sh: $n exited with code $code; restart ${restarts[$n]}/$max_restarts in ${delay}s" >&2
      next_start[$n]=$((now + delay))
    elif (( now >= ${next_start[$n]:-0} )); then
      start_process "$n"
    fi
  done
  if (( learner_done )); then
    all=1
    for n in "${names[@]}"; do [[ -n "${finished[$n]:-}" ]] || all=0; done
    (( all )) && break
    done_at=${done_at:-$now}
    if (( now - done_at > 30 )); then
      echo "run_local.sh: the learner finished but some processes did not stop within 30 s; stopping them" >&2
      stop_all
      break
    fi
  fi
done
end=$(date +%s.%N)
if [[ -n "$failure" ]]; then
  echo "run_local.sh: $failure; stopping the cluster. Logs in $out/logs; continue with: deploy/run_local.sh --resume $out" >&2
  tail -n 5 "$out"/logs/*.log "$out"/logs/*.err >&2 || true
  exit 1
fi
pid=()
"$root/deploy/shm_clean.sh" || true
wall=$(echo "$end - $start" | bc 2>/dev/null || awk "BEGIN {print $end - $start}")
restart_spec=""
for n in "${names[@]}"; do restart_spec+="${restart_spec:+,}$n=${restarts[$n]}"; done
"$bin/learner/airdrop-eval" --policy "$out/policy.pb" --run-dir "$out" --wall-seconds "$wall" \
  --restarts "$restart_spec" --trace-csv "$out/trajectories.csv"
if command -v gnuplot >/dev/null; then
  gnuplot -e "run='$out'; task='$task'" "$root/deploy/plots/run.gp" 2>"$out/logs/gnuplot.log" \
    && echo "figures: $out/curves.png $out/trajectories.png $out/parameters.png"
fi
echo "report: $out/report.json"
