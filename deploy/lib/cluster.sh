# shellcheck shell=bash
# The pieces deploy/run_local.sh (one host) and deploy/run_node.sh (one
# host's share of a run spread over several) are built on: the shared flags
# and their checks, the processes' command lines, and the supervisor that
# starts a set of processes, restarts a crashed one with backoff (the replay
# from its checkpoint, the learner resuming from its checkpoint, an actor as
# a new incarnation) and stops them all on exit.
#
# Sourced, not run. The caller sets `root`, calls cluster_defaults, feeds
# each argument to cluster_flag (which returns 1 for a flag it does not
# know), calls cluster_check, cluster_resolve, sets `out`, calls
# cluster_prepare, then cluster_supervise NAMES...
#
# The flags the programs take (--task, --replay, --seed, --domain, ...) have
# their defaults in the programs only: a flag not given stays empty here
# until cluster_resolve asks airdrop-learner for its value
# (--print-flags), which also checks every flag and the configuration.

cluster_die() { echo "${cluster_program:-cluster}: $*" >&2; exit 2; }
cluster_need() { [[ $# -ge 2 && -n "$2" ]] || cluster_die "$1 needs a value"; }

# The scripts' own flags get their defaults; the programs' flags start empty.
cluster_defaults() {
  actors=2 max_restarts=5 build=1
  task="" replay="" seed="" episodes="" domain="" out="" config=""
  peer_timeout="" run_id="" secure=0 security_dir=""
  transport="" discovery_server="" peers="" statistics=0
  sets=()
}

# cluster_flag "$@": consumes one shared flag (and its value); sets `shift_by`
# to how many arguments it took. Returns 1 when "$1" is not a shared flag.
cluster_flag() {
  shift_by=2
  case "$1" in
    --task) cluster_need "$@"; task="$2" ;;
    --replay) cluster_need "$@"; replay="$2" ;;
    --seed) cluster_need "$@"; seed="$2" ;;
    --episodes) cluster_need "$@"; episodes="$2" ;;
    --domain) cluster_need "$@"; domain="$2" ;;
    --out) cluster_need "$@"; out="$2" ;;
    --config) cluster_need "$@"; config="$2" ;;
    --set) cluster_need "$@"; sets+=("--set" "$2") ;;
    --max-restarts) cluster_need "$@"; max_restarts="$2" ;;
    --peer-timeout) cluster_need "$@"; peer_timeout="$2" ;;
    --run-id) cluster_need "$@"; run_id="$2" ;;
    --secure) secure=1; shift_by=1 ;;
    --security-dir) cluster_need "$@"; security_dir="$2"; secure=1 ;;
    --transport) cluster_need "$@"; transport="$2" ;;
    --discovery-server) cluster_need "$@"; discovery_server="$2" ;;
    --peers) cluster_need "$@"; peers="$2" ;;
    --statistics) statistics=1; shift_by=1 ;;
    --no-build) build=0; shift_by=1 ;;
    *) return 1 ;;
  esac
  return 0
}

# Checks the scripts' own flags; the programs check theirs (cluster_resolve).
cluster_check() {
  [[ "$max_restarts" =~ ^[0-9]+$ ]] || cluster_die "--max-restarts must be a non-negative integer, got '$max_restarts'"
  return 0
}

# The programs' flags that were given (or resolved), for airdrop-learner.
cluster_program_flags() {
  program_flags=()
  [[ -n "$task" ]] && program_flags+=(--task "$task")
  [[ -n "$replay" ]] && program_flags+=(--replay "$replay")
  [[ -n "$seed" ]] && program_flags+=(--seed "$seed")
  [[ -n "$episodes" ]] && program_flags+=(--episodes "$episodes")
  [[ -n "$config" ]] && program_flags+=(--config "$config")
  program_flags+=("${sets[@]+"${sets[@]}"}")
  [[ -n "$domain" ]] && program_flags+=(--domain "$domain")
  [[ -n "$peer_timeout" ]] && program_flags+=(--peer-timeout "$peer_timeout")
  [[ -n "$run_id" ]] && program_flags+=(--run-id "$run_id")
  (( secure )) && program_flags+=(--secure)
  [[ -n "$security_dir" ]] && program_flags+=(--security-dir "$security_dir")
  [[ -n "$transport" ]] && program_flags+=(--transport "$transport")
  [[ -n "$discovery_server" ]] && program_flags+=(--discovery-server "$discovery_server")
  [[ -n "$peers" ]] && program_flags+=(--peers "$peers")
  (( statistics )) && program_flags+=(--statistics)
  return 0
}

# Builds (unless --no-build) and checks the binaries, then asks
# airdrop-learner what every flag given, and every default, amounts to: it
# builds the configuration exactly as the run will and exits 2 naming a bad
# flag or field. Sets task, replay, seed, domain, peer_timeout and
# transport. Writes nothing.
cluster_resolve() {
  if (( build )); then
    "$root/deploy/install_deps.sh"
    "$root/deploy/build.sh" release
  fi
  bin="${AIRDROP_BIN:-$root/build/release}"
  local b printed line
  for b in actor/airdrop-actor replay/airdrop-replay learner/airdrop-learner learner/airdrop-eval; do
    [[ -x "$bin/$b" ]] || cluster_die "missing $bin/$b: build first (drop --no-build)"
  done
  cluster_program_flags
  printed="$("$bin/learner/airdrop-learner" --print-flags "${program_flags[@]}")" \
    || cluster_die "invalid flags or configuration"
  while IFS= read -r line; do
    case "${line%%=*}" in
      task) task="${line#*=}" ;;
      replay) replay="${line#*=}" ;;
      seed) seed="${line#*=}" ;;
      domain) domain="${line#*=}" ;;
      peer-timeout) peer_timeout="${line#*=}" ;;
      transport) transport="${line#*=}" ;;
    esac
  done <<<"$printed"
  return 0
}

# The flags that --resume must repeat to relaunch the same run.
cluster_saved_flags() {
  saved=(--task "$task" --replay "$replay" --seed "$seed"
         --max-restarts "$max_restarts" --peer-timeout "$peer_timeout" --run-id "$run_id")
  if (( secure )); then
    saved+=(--secure)
    [[ -n "$security_dir" ]] && saved+=(--security-dir "$(cd "$security_dir" 2>/dev/null && pwd || echo "$security_dir")")
  fi
  [[ -n "$transport" ]] && saved+=(--transport "$transport")
  [[ -n "$discovery_server" ]] && saved+=(--discovery-server "$discovery_server")
  [[ -n "$peers" ]] && saved+=(--peers "$peers")
  (( statistics )) && saved+=(--statistics)
  [[ -n "$episodes" ]] && saved+=(--episodes "$episodes")
  [[ -n "$config" ]] && saved+=(--config "$(cd "$(dirname "$config")" && pwd)/$(basename "$config")")
  saved+=("${sets[@]+"${sets[@]}"}")
}

# Sets run_args / proc_args for the resolved flags (cluster_resolve) and
# makes the folder. Needs `out` set.
cluster_prepare() {
  mkdir -p "$out/logs" || cluster_die "cannot create $out"
  run_args=(--task "$task" --replay "$replay" --seed "$seed")
  [[ -n "$episodes" ]] && run_args+=(--episodes "$episodes")
  [[ -n "$config" ]] && run_args+=(--config "$config")
  run_args+=("${sets[@]+"${sets[@]}"}")
  export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$root/deploy/qos/airdrop_qos.xml}"
  proc_args=(--domain "$domain" --out "$out" --peer-timeout "$peer_timeout" --run-id "$run_id")
  [[ -n "$transport" ]] && proc_args+=(--transport "$transport")
  [[ -n "$discovery_server" ]] && proc_args+=(--discovery-server "$discovery_server")
  [[ -n "$peers" ]] && proc_args+=(--peers "$peers")
  (( statistics )) && proc_args+=(--statistics)
  if (( secure )); then
    security_dir="${security_dir:-${AIRDROP_SECURITY_DIR:-$root/deploy/security/pki}}"
    # Makes the CA, identities, governance and permissions on first use.
    "$root/deploy/security/make_security.sh" --out "$security_dir" >/dev/null \
      || cluster_die "cannot make the security files in $security_dir (deploy/security/make_security.sh)"
    proc_args+=(--security-dir "$security_dir")
  fi
  return 0
}

# ---- supervision -------------------------------------------------------
declare -A pid=() restarts=() next_start=() finished=()
names=()

cluster_start() {  # name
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

cluster_stop_all() {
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

# Starts every process of `names` and supervises them until each has exited
# 0 (or, once the learner is done, exited at all). Sets `failure` (empty on
# success), `cluster_wall` (seconds) and restarts[].
cluster_supervise() {
  local n now code delay all done_at="" start end
  for n in "${names[@]}"; do restarts[$n]=0; done
  # The learner writes learner.json when its training is over, then
  # collects the others' exit summaries for a while; a process that crashes
  # after that is not restarted (a new one would wait for a run that ended).
  touch "$out/logs/.supervise-start"
  start=$(date +%s.%N)
  for n in "${names[@]}"; do cluster_start "$n"; done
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
        if (( learner_done )) || [[ "$out/learner.json" -nt "$out/logs/.supervise-start" ]]; then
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
        echo "${cluster_program:-cluster}: $n exited with code $code; restart ${restarts[$n]}/$max_restarts in ${delay}s" >&2
        next_start[$n]=$((now + delay))
      elif (( now >= ${next_start[$n]:-0} )); then
        cluster_start "$n"
      fi
    done
    all=1
    for n in "${names[@]}"; do [[ -n "${finished[$n]:-}" ]] || all=0; done
    (( all )) && break
    if (( learner_done )); then
      done_at=${done_at:-$now}
      if (( now - done_at > 30 )); then
        echo "${cluster_program:-cluster}: the learner finished but some processes did not stop within 30 s; stopping them" >&2
        cluster_stop_all
        break
      fi
    fi
  done
  end=$(date +%s.%N)
  cluster_wall=$(echo "$end - $start" | bc 2>/dev/null || awk "BEGIN {print $end - $start}")
  [[ -n "$failure" ]] && return 0
  pid=()
  "$root/deploy/shm_clean.sh" || true
  return 0
}

# "replay=0,learner=1,actor-0=0": restarts of every supervised process.
cluster_restart_spec() {
  local n spec=""
  for n in "${names[@]}"; do spec+="${spec:+,}$n=${restarts[$n]}"; done
  echo "$spec"
}

# The learner's host: the Monte-Carlo test of the final policy and
# report.json from every summary in $out (the learner collected the other
# hosts' over DDS), then the figures.
cluster_report() {
  "$bin/learner/airdrop-eval" --policy "$out/policy.pb" --run-dir "$out" --wall-seconds "$cluster_wall" \
    --restarts "$(cluster_restart_spec)" --trace-csv "$out/trajectories.csv"
  if command -v gnuplot >/dev/null; then
    gnuplot -e "run='$out'; task='$task'" "$root/deploy/plots/run.gp" 2>"$out/logs/gnuplot.log" \
      && echo "figures: $out/curves.png $out/trajectories.png $out/parameters.png"
  fi
  echo "report: $out/report.json"
}
