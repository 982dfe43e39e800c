#!/usr/bin/env bash
# Launches a local airdrop cluster: one replay service, one learner and N
# actors as separate processes on one DDS domain; shows progress; supervises
# them (a crashed process is restarted with backoff: the replay from its
# checkpoint, the learner resuming from its checkpoint, an actor as a new
# incarnation); at the episode budget stops everything, runs the
# 1000-episode Monte-Carlo test and writes DIR/report.json. Ctrl-C / SIGTERM
# stops every process it started; --resume DIR continues such a run later.
#
# Usage: deploy/run_local.sh [--task turn_round|guidance|drop] [--actors N]
#          [--replay per|uniform] [--seed S] [--episodes M] [--domain D]
#          [--out DIR] [--config FILE] [--set FIELD=VALUE ...] [--no-build]
#          [--max-restarts N] [--peer-timeout SEC] [--run-id ID]
#          [--secure] [--security-dir DIR] [--transport shm+udp|udp]
#          [--discovery-server HOST:PORT] [--peers HOST,...] [--statistics]
#        deploy/run_local.sh --resume DIR [--no-build] [--domain D]
# The run's processes share the DDS partition airdrop.<run id> (a new random
# id unless --run-id; kept by --resume) and ignore every sample from outside
# the run. --secure turns on DDS Security (deploy/security/make_security.sh
# makes the identities in --security-dir on first use). The same pieces
# (deploy/lib/cluster.sh) run one host's share of a run spread over several
# hosts: deploy/run_node.sh. A flag not given takes the programs' default
# (`airdrop-learner --print-flags` lists them); --actors is 2.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cluster_program=run_local.sh
# shellcheck source=lib/cluster.sh
source "$root/deploy/lib/cluster.sh"

cluster_defaults
resume_dir=""
usage() { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; }
die() { cluster_die "$@"; }
parse() {
  while [[ $# -gt 0 ]]; do
    if cluster_flag "$@"; then shift "$shift_by"; continue; fi
    case "$1" in
      --actors) cluster_need "$@"; actors="$2"; shift 2 ;;
      --resume) cluster_need "$@"; resume_dir="$2"; shift 2 ;;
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
cluster_check
[[ "$actors" =~ ^[0-9]+$ ]] && (( actors >= 1 && actors <= 64 )) || die "--actors must be an integer in [1, 64], got '$actors'"
if [[ -z "$run_id" ]]; then
  run_id="r$(date +%Y%m%d-%H%M%S)-$(od -An -N4 -tx4 /dev/urandom | tr -d ' ')"
fi
cluster_resolve
out="${out:-runs/${task}-${replay}-a${actors}-s${seed}}"
cluster_prepare

resuming=0
if [[ -n "$resume_dir" ]]; then
  resuming=1
else
  rm -f "$out"/*.json "$out"/*.pb "$out"/*.pb.prev "$out"/metrics.csv "$out"/validation.csv
  # What --resume needs to relaunch the same run.
  cluster_saved_flags
  saved+=(--actors "$actors")
  printf '%s\n' "${saved[@]}" > "$out/run_local.args.tmp" && mv "$out/run_local.args.tmp" "$out/run_local.args" \
    || die "cannot write $out/run_local.args"
fi
rm -f "$out/report.json"

names=(replay learner)
for ((i = 0; i < actors; i++)); do names+=("actor-$i"); done
cleanup() {
  local code=$?
  trap - INT TERM EXIT
  cluster_stop_all
  exit "$code"
}
trap 'echo "run_local.sh: interrupted, stopping the cluster (continue with: deploy/run_local.sh --resume $out)" >&2; exit 130' INT TERM
trap cleanup EXIT

echo "airdrop: task=$task replay=$replay actors=$actors seed=$seed domain=$domain run=$run_id$( ((secure)) && echo ' secure') out=$out$( ((resuming)) && echo ' (resuming)')"
cluster_supervise
if [[ -n "$failure" ]]; then
  echo "run_local.sh: $failure; stopping the cluster. Logs in $out/logs; continue with: deploy/run_local.sh --resume $out" >&2
  tail -n 5 "$out"/logs/*.log "$out"/logs/*.err >&2 || true
  exit 1
fi
cluster_report
