#!/usr/bin/env bash
# Makes the PKI and the signed DDS-Security documents of airdrop's --secure
# mode (Fast DDS builtin plugins PKI-DH, Access-Permissions, AES-GCM-GMAC).
#
# Usage: deploy/security/make_security.sh [--out DIR] [--force] [--days N]
#   --out DIR  where to write (default: $AIRDROP_SECURITY_DIR, else
#              <repo>/deploy/security/pki)
#   --force    make everything anew, a new CA included (peers holding the old
#              ca.pem then no longer authenticate)
#   --days N   validity of the CA, certificates and permissions (default 3650)
#
# Files made in DIR (deploy/security/README.md says what each one is for):
#   ca.key ca.pem                           the CA (EC P-256); signs everything
#   <role>.key <role>.pem                   identity of replay|learner|actor|monitor
#   governance.xml governance.p7s           domain rules, S/MIME signed by the CA
#   permissions-<role>.xml .p7s             what each role may publish/subscribe
#
# Idempotent: with everything present and valid it changes nothing and says
# so. Otherwise, with a valid CA it (re)makes only what is missing, invalid,
# expiring within the hour, or out of date with the rules below (e.g. after
# this script's permissions were edited); without a usable CA (ca.key and
# ca.pem) in a non-empty DIR it refuses unless --force. Keys are mode 600.
# Needs only openssl. Exit status: 0 done, 1 failure, 2 bad usage.
set -euo pipefail

readonly ROLES=(replay learner actor monitor)
readonly SUBJECT_O="airdrop"
# DDS domain ids the rules cover: all the default port mapping allows
# (common/dds/topics.h kMaxDomainId).
readonly DOMAIN_MIN=0
readonly DOMAIN_MAX=232
# Partitions: every run lives in "airdrop.<run_id>"; tools (monitor) may join
# with "*". Fast DDS matches these as fnmatch patterns against each partition
# name of an endpoint's Publisher/Subscriber ("*" also matches the empty
# partition and the literal "*"; "airdrop.*" matches neither).
readonly PROCESS_PARTITION='airdrop.*'
readonly MONITOR_PARTITION='*'
# Re-make what expires within this many seconds.
readonly EXPIRY_MARGIN_S=3600

die() { echo "make_security.sh: error: $*" >&2; exit 1; }
usage() { sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}"; }

script_path="${BASH_SOURCE[0]}"
[[ "$script_path" == */* ]] || script_path="./$script_path"
script_dir="$(cd "${script_path%/*}" && pwd)"
repo_root="$(cd "$script_dir/../.." && pwd)"
out="${AIRDROP_SECURITY_DIR:-$repo_root/deploy/security/pki}"
force=0
days=3650
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) [[ $# -ge 2 && -n "$2" ]] || { echo "make_security.sh: --out needs a directory" >&2; exit 2; }
           out="$2"; shift 2 ;;
    --out=*) out="${1#--out=}"; [[ -n "$out" ]] || { echo "make_security.sh: --out needs a directory" >&2; exit 2; }
             shift ;;
    --force) force=1; shift ;;
    --days) [[ $# -ge 2 ]] || { echo "make_security.sh: --days needs a number" >&2; exit 2; }
            days="$2"; shift 2 ;;
    --days=*) days="${1#--days=}"; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "make_security.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$days" =~ ^[0-9]+$ && "$days" -ge 1 && "$days" -le 36500 ]] ||
  { echo "make_security.sh: --days must be a whole number of days in 1..36500, not '$days'" >&2; exit 2; }

command -v openssl >/dev/null 2>&1 ||
  die "openssl not found on PATH (Debian: apt-get install openssl)"
mkdir -p -- "$out" 2>/dev/null || die "cannot create directory '$out'"
out="$(cd -- "$out" && pwd)"
[[ -w "$out" && -x "$out" ]] || die "directory '$out' is not writable"

# ---------------------------------------------------------------- documents
# The topics each role may publish and subscribe (DDS names, common/dds/topics.h).
publish_topics() {
  case "$1" in
    actor)   echo "airdrop/transitions airdrop/episodes airdrop/status airdrop/summaries" ;;
    learner) echo "airdrop/weights airdrop/control airdrop/sample_requests airdrop/priority_updates airdrop/status airdrop/acks" ;;
    replay)  echo "airdrop/sample_batches airdrop/status airdrop/acks airdrop/summaries" ;;
    monitor) echo "" ;;
  esac
}
subscribe_topics() {
  case "$1" in
    actor)   echo "airdrop/weights airdrop/control airdrop/status airdrop/acks" ;;
    learner) echo "airdrop/sample_batches airdrop/episodes airdrop/status airdrop/control airdrop/summaries" ;;
    replay)  echo "airdrop/transitions airdrop/sample_requests airdrop/priority_updates airdrop/control airdrop/status" ;;
    monitor) echo "airdrop/* _fastdds_statistics_*" ;;
  esac
}
partition_of() { if [[ "$1" == monitor ]]; then echo "$MONITOR_PARTITION"; else echo "$PROCESS_PARTITION"; fi; }
# The certificate subject as Fast DDS compares it (RFC 2253 order).
subject_rfc2253() { echo "CN=airdrop-$1,O=$SUBJECT_O"; }

domains_xml() {
  local indent="$1"
  printf '%s<domains>\n%s  <id_range>\n%s    <min>%s</min>\n%s    <max>%s</max>\n%s  </id_range>\n%s</domains>\n' \
    "$indent" "$indent" "$indent" "$DOMAIN_MIN" "$indent" "$DOMAIN_MAX" "$indent" "$indent"
}

governance_xml() {
  cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<!-- airdrop DDS-Security governance, made by deploy/security/make_security.sh
     and signed by the airdrop CA as governance.p7s (the file DDS loads).
     Edit the script, not this file. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
$(domains_xml "      ")
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
}

# criteria_xml <publish|subscribe> <partition> <topics...>
criteria_xml() {
  local kind="$1" partition="$2"; shift 2
  [[ $# -gt 0 ]] || return 0
  echo "        <$kind>"
  echo "          <topics>"
  local topic
  for topic in "$@"; do echo "            <topic>$topic</topic>"; done
  echo "          </topics>"
  echo "          <partitions>"
  echo "            <partition>$partition</partition>"
  echo "          </partitions>"
  echo "        </$kind>"
}

# The Fast DDS statistics writers (topics _fastdds_statistics_*, no
# partition) that FASTDDS_STATISTICS turns on: Fast DDS 2.9.1 crashes
# (SIGSEGV) when access control refuses one, so the process roles may
# publish them (encrypted like every topic; only the monitor may read them).
# A rule of its own: Fast DDS matches an endpoint's partitions against the
# partitions of every <publish> of the rule that names its topic, not only
# of the <publish> that names it; "*" here must not widen the airdrop topics.
# The monitor publishes nothing, so it must run without FASTDDS_STATISTICS.
statistics_rule() {
  [[ "$1" != monitor ]] || return 0
  echo "      <allow_rule>"
  domains_xml "        "
  (set -f; criteria_xml publish '*' '_fastdds_statistics_*')
  echo "      </allow_rule>"
}

# permissions_xml <role> <not_before> <not_after>  (UTC, YYYY-MM-DDTHH:MM:SS)
permissions_xml() {
  local role="$1" not_before="$2" not_after="$3" partition
  partition="$(partition_of "$role")"
  # shellcheck disable=SC2046  # word splitting of the topic lists is intended
  cat <<EOF
<?xml version="1.0" encoding="utf-8"?>
<!-- airdrop DDS-Security permissions of role "$role", made by
     deploy/security/make_security.sh and signed by the airdrop CA as
     permissions-$role.p7s (the file DDS loads). Edit the script, not this
     file. Validity is UTC (Fast DDS 2.9 reads it as local time; not_before
     is a day early to absorb that). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="airdrop-$role">
      <subject_name>$(subject_rfc2253 "$role")</subject_name>
      <validity>
        <not_before>$not_before</not_before>
        <not_after>$not_after</not_after>
      </validity>
      <allow_rule>
$(domains_xml "        "
  set -f
  criteria_xml publish "$partition" $(publish_topics "$role")
  criteria_xml subscribe "$partition" $(subscribe_topics "$role"))
      </allow_rule>
$(statistics_rule "$role")
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
}

# ---------------------------------------------------------------- openssl
work="$(mktemp -d "$out/.make_security.XXXXXX")" || die "cannot create a temporary directory in '$out'"
trap 'rm -rf -- "$work"' EXIT
cat >"$work/openssl.cnf" <<'EOF'
# Minimal config: independent of the system's openssl.cnf.
[ req ]
distinguished_name = dn
prompt = no
[ dn ]
[ v3_ca ]
basicConstraints = critical, CA:TRUE
# digitalSignature: the CA also S/MIME-signs governance and permissions.
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[ v3_identity ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF

ossl() {  # openssl with its chatter kept for the error message
  if ! openssl "$@" >"$work/ossl.log" 2>&1; then
    cat "$work/ossl.log" >&2
    die "openssl $1 failed (see above)"
  fi
}
new_key() { (umask 077; ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 \
                              -pkeyopt ec_param_enc:named_curve -out "$1"); }
pubkey_of_key() { openssl pkey -in "$1" -pubout 2>/dev/null; }
pubkey_of_cert() { openssl x509 -in "$1" -noout -pubkey 2>/dev/null; }
key_matches_cert() {
  local a b
  a="$(pubkey_of_key "$1")" && b="$(pubkey_of_cert "$2")" && [[ -n "$a" && "$a" == "$b" ]]
}
not_expiring() { openssl x509 -in "$1" -noout -checkend "$EXPIRY_MARGIN_S" >/dev/null 2>&1; }
subject_of() { openssl x509 -in "$1" -noout -subject -nameopt RFC2253 2>/dev/null | sed 's/^subject=//'; }
# signed_content_is <p7s> <xml> <ca.pem>: the signature verifies against the CA
# and carries exactly the xml file (S/MIME text mode turns LF into CRLF).
signed_content_is() {
  local content
  content="$(openssl smime -verify -text -in "$1" -CAfile "$3" 2>/dev/null | tr -d '\r')" || return 1
  [[ "$content" == "$(tr -d '\r' <"$2")" ]]
}
sign() {  # sign <xml> <p7s> <ca.pem> <ca.key>
  ossl smime -sign -text -in "$1" -out "$2" -signer "$3" -inkey "$4"
}
utc() { date -u -d "$1" +%Y-%m-%dT%H:%M:%S; }

# ---------------------------------------------------------------- what exists
all_files=(ca.key ca.pem governance.xml governance.p7s)
for role in "${ROLES[@]}"; do
  all_files+=("$role.key" "$role.pem" "permissions-$role.xml" "permissions-$role.p7s")
done
any_exists=0
for f in "${all_files[@]}"; do [[ -e "$out/$f" ]] && any_exists=1; done

ca_ok=0
ca_problem=""
if [[ ! -f "$out/ca.key" ]]; then ca_problem="ca.key is missing"
elif [[ ! -f "$out/ca.pem" ]]; then ca_problem="ca.pem is missing"
elif ! key_matches_cert "$out/ca.key" "$out/ca.pem"; then ca_problem="ca.key does not belong to ca.pem (or either is unreadable)"
elif ! not_expiring "$out/ca.pem"; then ca_problem="ca.pem has expired or expires within the hour"
else ca_ok=1
fi

if [[ $force -eq 0 && $any_exists -eq 1 && $ca_ok -eq 0 ]]; then
  die "'$out' holds airdrop security files but no usable CA: $ca_problem. Without the CA nothing can be checked or (re)signed. Run with --force to make a new PKI (every host then needs the new files), or point --out elsewhere."
fi

made=()
ca="$out/ca.pem"
ca_key="$out/ca.key"
if [[ $force -eq 1 || $ca_ok -eq 0 ]]; then
  new_key "$work/ca.key"
  ossl req -x509 -new -key "$work/ca.key" -subj "/O=$SUBJECT_O/CN=airdrop-ca" -days "$days" -sha256 \
    -config "$work/openssl.cnf" -extensions v3_ca -out "$work/ca.pem"
  ca="$work/ca.pem"
  ca_key="$work/ca.key"
  made+=(ca.key ca.pem)
fi
new_ca=$(( force == 1 || ca_ok == 0 ))

# Identities.
for role in "${ROLES[@]}"; do
  key="$out/$role.key"; cert="$out/$role.pem"
  if [[ $new_ca -eq 0 && -f "$key" && -f "$cert" ]] &&
     openssl verify -CAfile "$ca" "$cert" >/dev/null 2>&1 &&
     key_matches_cert "$key" "$cert" && not_expiring "$cert" &&
     [[ "$(subject_of "$cert")" == "$(subject_rfc2253 "$role")" ]]; then
    continue
  fi
  new_key "$work/$role.key"
  ossl req -new -key "$work/$role.key" -subj "/O=$SUBJECT_O/CN=airdrop-$role" \
    -config "$work/openssl.cnf" -out "$work/$role.csr"
  ossl x509 -req -in "$work/$role.csr" -CA "$ca" -CAkey "$ca_key" \
    -set_serial "0x$(openssl rand -hex 15)" -days "$days" -sha256 \
    -extfile "$work/openssl.cnf" -extensions v3_identity -out "$work/$role.pem"
  rm -f "$work/$role.csr"
  made+=("$role.key" "$role.pem")
done

# Governance: deterministic, so "out of date" is a byte comparison.
governance_xml >"$work/governance.xml.want"
if [[ $new_ca -eq 1 || ! -f "$out/governance.xml" || ! -f "$out/governance.p7s" ]] ||
   ! cmp -s "$work/governance.xml.want" "$out/governance.xml" ||
   ! signed_content_is "$out/governance.p7s" "$out/governance.xml" "$ca"; then
  mv "$work/governance.xml.want" "$work/governance.xml"
  sign "$work/governance.xml" "$work/governance.p7s" "$ca" "$ca_key"
  made+=(governance.xml governance.p7s)
fi

# Permissions: deterministic given their validity dates, which are kept if
# the existing file's are still good.
now_epoch="$(date -u +%s)"
for role in "${ROLES[@]}"; do
  xml="$out/permissions-$role.xml"; p7s="$out/permissions-$role.p7s"
  if [[ $new_ca -eq 0 && -f "$xml" && -f "$p7s" ]]; then
    nb="$(sed -n 's:.*<not_before>\(.*\)</not_before>.*:\1:p' "$xml" | head -n 1)"
    na="$(sed -n 's:.*<not_after>\(.*\)</not_after>.*:\1:p' "$xml" | head -n 1)"
    na_epoch="$(date -u -d "$na" +%s 2>/dev/null || echo 0)"
    if [[ -n "$nb" && -n "$na" ]] && (( na_epoch > now_epoch + EXPIRY_MARGIN_S )) &&
       permissions_xml "$role" "$nb" "$na" | cmp -s - "$xml" &&
       signed_content_is "$p7s" "$xml" "$ca"; then
      continue
    fi
  fi
  permissions_xml "$role" "$(utc '-1 day')" "$(utc "+$days days")" >"$work/permissions-$role.xml"
  sign "$work/permissions-$role.xml" "$work/permissions-$role.p7s" "$ca" "$ca_key"
  made+=("permissions-$role.xml" "permissions-$role.p7s")
done

if [[ ${#made[@]} -eq 0 ]]; then
  echo "make_security.sh: '$out' is up to date (CA, ${#ROLES[@]} identities, governance and permissions valid); nothing to do"
  exit 0
fi

# Install: one rename per file, keys before the certificates that use them.
for f in "${made[@]}"; do
  case "$f" in *.key) chmod 600 "$work/$f" ;; *) chmod 644 "$work/$f" ;; esac
  mv -f -- "$work/$f" "$out/$f" || die "cannot write '$out/$f'"
done
chmod 600 "$out"/*.key
if [[ $new_ca -eq 1 && $any_exists -eq 1 ]]; then
  echo "make_security.sh: made a NEW CA in '$out': every host needs the new files"
fi
echo "make_security.sh: wrote ${#made[@]} files in '$out': ${made[*]}"
