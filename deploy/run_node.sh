#!/usr/bin/env bash
# Starts one host's share of an airdrop run spread over several hosts, and
# supervises it as deploy/run_local.sh does (a crashed process is restarted
# with backoff; Ctrl-C / SIGTERM stops what this script started). Every host
# of the run gets the same --run-id, --domain, task and configuration flags.
#
# Usage: deploy/run_node.sh --role replay|learner|actors|discovery --run-id ID
#          [--actors N] [--first-index I] [--domain D] [--out DIR]
#          [--task turn_round|guidance|drop] [--replay per|uniform] [--seed S]
#          [--episodes M] [--config FILE] [--set FIELD=VALUE ...]
#          [--transport shm+udp|udp] [--discovery-server HOST:PORT]
#          [--peers HOST,...] [--statistics] [--secure] [--security-dir DIR]
#          [--max-restarts N] [--peer-timeout SEC] [--resume] [--no-build]
#   --role replay     the replay service (one per run)
#   --role learner    the learner (one per run). When the run ends it collects
#                     every host's exit summaries over DDS, runs the
#                     Monte-Carlo test and writes DIR/report.json.
#   --role actors     N actors (default 2) with indices I .. I+N-1 (default
#                     I = 0); give each host its own range.
#   --role discovery  a Fast DDS discovery server (`fastdds discovery`) at
#                     --discovery-server HOST:PORT, HOST being this host's
#                     address; the other roles then take the same
#                     --discovery-server instead of multicast discovery.
# Discovery is multicast unless --discovery-server or --peers (unicast to
# every host of the run, this one included) is given. --transport udp
# leaves out shared memory (e.g. hosts emulated by network namespaces that
# share /dev/shm). --resume continues from the checkpoints in DIR;
# without it DIR's earlier results are removed. A flag not given takes the
# programs' default (`airdrop-learner --print-flags` lists them).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cluster_program=run_node.sh
# shellcheck source=lib/cluster.sh
source "$root/deploy/lib/cluster.sh"

cluster_defaults
role="" first_index=0 resume=0 actors_given=0
usage() { sed -n '2,30p' "$0" | sed 's/^# \{0,1\}//'; }
die() { cluster_die "$@"; }
while [[ $# -gt 0 ]]; do
  if cluster_flag "$@"; then shift "$shift_by"; continue; fi
  case "$1" in
    --role) cluster_need "$@"; role="$2"; shift 2 ;;
    --actors) cluster_need "$@"; actors="$2"; actors_given=1; shift 2 ;;
    --first-index) cluster_need "$@"; first_index="$2"; shift 2 ;;
    --resume) resume=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown flag $1 (see --help)" ;;
  esac
done
[[ -n "$role" ]] || die "--role is required (replay, learner, actors or discovery)"
case "$role" in replay|learner|actors|discovery) ;; *) die "--role must be replay, learner, actors or discovery, got '$role'" ;; esac
cluster_check

if [[ "$role" == discovery ]]; then
  # fastdds's flags, not the programs': checked here.
  [[ "$discovery_server" =~ ^[^:,]+:[0-9]{1,5}$ ]] || die "--role discovery needs --discovery-server HOST:PORT (this host's address)"
  command -v fastdds >/dev/null || die "fastdds (Debian package fastdds-tools) is not installed"
  host="${discovery_server%:*}" port="${discovery_server##*:}"
  echo "airdrop: discovery server id 0 at $host:$port"
  # exec: SIGTERM to this script stops the server.
  exec fastdds discovery -i 0 -l "$host" -p "$port"
fi

[[ -n "$run_id" ]] || die "--run-id is required: every host of the run must give the same one"
(( actors_given )) && [[ "$role" != actors ]] && die "--actors is for --role actors"
[[ "$actors" =~ ^[0-9]+$ ]] && (( actors >= 1 && actors <= 64 )) || die "--actors must be an integer in [1, 64], got '$actors'"
[[ "$first_index" =~ ^[0-9]+$ ]] && (( first_index + actors <= 1024 )) || die "--first-index must be a non-negative integer (index + actors <= 1024), got '$first_index'"
cluster_resolve
out="${out:-runs/${run_id}-${role}}"
cluster_prepare
if (( ! resume )); then
  rm -f "$out"/*.json "$out"/*.pb "$out"/*.pb.prev "$out"/metrics.csv "$out"/validation.csv
fi
rm -f "$out/report.json"

case "$role" in
  replay) names=(replay) ;;
  learner) names=(learner) ;;
  actors) names=(); for ((i = first_index; i < first_index + actors; i++)); do names+=("actor-$i"); done ;;
esac
cleanup() {
  local code=$?
  trap - INT TERM EXIT
  cluster_stop_all
  exit "$code"
}
trap 'echo "run_node.sh: interrupted, stopping ${names[*]} (continue with the same command and --resume)" >&2; exit 130' INT TERM
trap cleanup EXIT

echo "airdrop: role=$role (${names[*]}) task=$task run=$run_id domain=$domain transport=$transport discovery=$( [[ -n "$discovery_server" ]] && echo "server $discovery_server" || { [[ -n "$peers" ]] && echo "peers $peers" || echo multicast; })$( ((secure)) && echo ' secure') out=$out"
cluster_supervise
if [[ -n "$failure" ]]; then
  echo "run_node.sh: $failure; stopping ${names[*]}. Logs in $out/logs" >&2
  tail -n 5 "$out"/logs/*.log "$out"/logs/*.err >&2 || true
  exit 1
fi
if [[ "$role" == learner ]]; then
  cluster_report
fi
