/* airdrop-cyclone-status: reads a running airdrop cluster's "airdrop/status"
 * topic with Eclipse Cyclone DDS (C API), a second DDS implementation that
 * shares no code with the cluster's Fast DDS. The type comes from the
 * project's own idl/airdrop.idl through Cyclone's idlc
 * (tests/interop/CMakeLists.txt), so this proves that any DDS tool with the
 * IDL file can monitor a run.
 *
 *   airdrop-cyclone-status --domain D --run-id ID [--count N] [--timeout S]
 *                          [--roles LIST] [--interface ADDR] [--peer ADDR]
 *                          [--print-config]
 *
 * Prints one line per status sample on stdout, e.g.
 *   status process=actor-0 role=actor index=0 incarnation=3f2a... uptime_s=1.50
 *          steps=5120 episodes=40 wins=31 sent=5120 received=0 dropped=0
 *          rejected=0 weights=v210 queue=0 table=0 served=0 rate=3410.0 note=""
 * and progress / errors on stderr. Exit codes:
 *   0  --count N samples received (and, with --roles, at least one from each
 *      role listed); with --count 0 (watch until --timeout or Ctrl-C): at
 *      least one sample received;
 *   1  timeout before that (the message says how many samples and how many
 *      matched writers there were);
 *   2  bad command line;  3  DDS error;  130  SIGINT / SIGTERM before the goal.
 *
 * Discovery with Fast DDS 2.9 on this platform (shared/PLATFORM.md): Fast DDS
 * announces only its non-loopback addresses, so Cyclone must use the
 * machine's interface, not lo. The participant is configured by the XML of
 * kConfigFormat, passed to dds_create_domain: bound to one IPv4 interface
 * (--interface, default the interface of the default route), a unicast peer
 * (--peer, default that same address: the cluster on this host) besides
 * multicast, and SPDP every 250 ms as the cluster's own participants do.
 *
 * QoS: BEST_EFFORT, VOLATILE, KEEP_LAST reader in partition airdrop.<run id>
 * (common/dds/participant.h RunPartition). A best-effort volatile reader
 * matches the cluster's status writers (deploy/qos/airdrop_qos.xml "status")
 * and never acknowledges, so it cannot slow the run down.
 */
#include <arpa/inet.h>
#include <errno.h>
#include <ifaddrs.h>
#include <inttypes.h>
#include <net/if.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "airdrop.h" /* Cyclone idlc output of idl/airdrop.idl */
#include "dds/dds.h"
#include "dds/version.h"

#define PROGRAM "airdrop-cyclone-status"
#define MAX_ROLES 16
#define ROLE_LEN 64
#define TAKE_MAX 16

/* The Cyclone DDS configuration: %s = interface address, peer address. */
static const char kConfigFormat[] =
    "<CycloneDDS xmlns=\"https://cdds.io/config\">"
    "<Domain Id=\"any\">"
    "<General><Interfaces><NetworkInterface address=\"%s\"/></Interfaces></General>"
    "<Discovery>"
    "<Peers><Peer Address=\"%s\"/></Peers>"
    "<SPDPInterval>250ms</SPDPInterval>"
    "</Discovery>"
    "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing>"
    "</Domain>"
    "</CycloneDDS>";

static volatile sig_atomic_t g_stop = 0;
static void OnSignal(int sig) {
  (void)sig;
  g_stop = 1;
}

static void Usage(FILE* out) {
  fprintf(
      out,
      "usage: " PROGRAM
      " --domain D --run-id ID [--count N] [--timeout S] [--roles LIST]\n"
      "       [--interface ADDR] [--peer ADDR] [--print-config]\n"
      "Reads airdrop/status of run ID (DDS partition airdrop.ID) on DDS domain D with Cyclone DDS\n"
      "and prints one line per sample.\n"
      "  --count N       exit 0 after N samples (default 0: watch until --timeout or Ctrl-C)\n"
      "  --timeout S     give up after S seconds, exit 1 (default 30; 0 = never)\n"
      "  --roles LIST    with --count: also wait for a sample of each role, e.g.\n"
      "                  replay,learner,actor\n"
      "  --interface A   IPv4 address of the interface to use (default: that of the default\n"
      "                  route's interface, else the first non-loopback interface that is up)\n"
      "  --peer A        unicast discovery peer (default: the interface address, i.e. a cluster\n"
      "                  on this host); multicast discovery is used as well\n"
      "  --print-config  print the Cyclone DDS XML configuration and exit\n");
}

static bool ParseLong(const char* s, long min, long max, long* out) {
  char* end = NULL;
  errno = 0;
  const long v = strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < min || v > max) return false;
  *out = v;
  return true;
}

static bool ParseDouble(const char* s, double min, double* out) {
  char* end = NULL;
  errno = 0;
  const double v = strtod(s, &end);
  if (errno != 0 || end == s || *end != '\0' || !(v >= min)) return false;
  *out = v;
  return true;
}

static bool IsIpv4(const char* s) {
  struct in_addr a;
  return inet_pton(AF_INET, s, &a) == 1;
}

/* Same rule as common/dds/participant.cc RunIdError: 1..64 of [A-Za-z0-9_.-]. */
static bool ValidRunId(const char* s) {
  const size_t n = strlen(s);
  if (n == 0 || n > 64) return false;
  for (size_t i = 0; i < n; ++i) {
    const char c = s[i];
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
          c == '-' || c == '.')) {
      return false;
    }
  }
  return true;
}

/* The name of the interface of the IPv4 default route (/proc/net/route), or "". */
static void DefaultRouteInterface(char* name, size_t size) {
  name[0] = '\0';
  FILE* f = fopen("/proc/net/route", "r");
  if (f == NULL) return;
  char line[512];
  if (fgets(line, sizeof line, f) == NULL) { /* header */
    fclose(f);
    return;
  }
  while (fgets(line, sizeof line, f) != NULL) {
    char iface[IF_NAMESIZE + 1];
    unsigned long dest = 1, gateway = 0, flags = 0;
    if (sscanf(line, "%16s %lx %lx %lx", iface, &dest, &gateway, &flags) == 4 && dest == 0 &&
        (flags & 1UL)) {
      snprintf(name, size, "%s", iface);
      break;
    }
  }
  fclose(f);
}

/* The IPv4 address to bind to: the default route's interface's, else the
 * first non-loopback interface that is up. Returns false if there is none. */
static bool FindInterfaceAddress(char* addr, size_t addr_size, char* name, size_t name_size) {
  char route_iface[IF_NAMESIZE + 1];
  DefaultRouteInterface(route_iface, sizeof route_iface);
  struct ifaddrs* list = NULL;
  if (getifaddrs(&list) != 0) return false;
  bool found = false;
  for (int pass = 0; pass < 2 && !found; ++pass) {
    for (struct ifaddrs* i = list; i != NULL; i = i->ifa_next) {
      if (i->ifa_addr == NULL || i->ifa_addr->sa_family != AF_INET) continue;
      if (!(i->ifa_flags & IFF_UP) || (i->ifa_flags & IFF_LOOPBACK)) continue;
      if (pass == 0 && (route_iface[0] == '\0' || strcmp(i->ifa_name, route_iface) != 0)) continue;
      const struct sockaddr_in* sin = (const struct sockaddr_in*)(const void*)i->ifa_addr;
      if (inet_ntop(AF_INET, &sin->sin_addr, addr, (socklen_t)addr_size) != NULL) {
        snprintf(name, name_size, "%s", i->ifa_name);
        found = true;
        break;
      }
    }
  }
  freeifaddrs(list);
  return found;
}

/* A received string on one line: control characters and '"' replaced. */
static void PrintClean(const char* s) {
  if (s == NULL) return;
  for (; *s != '\0'; ++s) {
    const unsigned char c = (unsigned char)*s;
    putchar(c < 0x20 || c == 0x7f || c == '"' ? '?' : c);
  }
}

static double Seconds(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int main(int argc, char** argv) {
  long domain = -1, count = 0;
  double timeout_s = 30;
  const char* run_id = NULL;
  const char* roles_arg = NULL;
  char iface_addr[INET_ADDRSTRLEN] = "";
  char iface_name[IF_NAMESIZE + 1] = "";
  char peer_addr[INET_ADDRSTRLEN] = "";
  bool print_config = false;

  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
    bool ok = true;
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      Usage(stdout);
      return 0;
    } else if (strcmp(a, "--print-config") == 0) {
      print_config = true;
      continue;
    } else if (v == NULL) {
      fprintf(stderr, PROGRAM ": %s needs a value (or is unknown)\n", a);
      Usage(stderr);
      return 2;
    } else if (strcmp(a, "--domain") == 0) {
      ok = ParseLong(v, 0, 232, &domain); /* kMaxDomainId of common/dds/topics.h */
    } else if (strcmp(a, "--run-id") == 0) {
      run_id = v;
      ok = ValidRunId(v);
    } else if (strcmp(a, "--count") == 0) {
      ok = ParseLong(v, 0, 1000000000L, &count);
    } else if (strcmp(a, "--timeout") == 0) {
      ok = ParseDouble(v, 0, &timeout_s);
    } else if (strcmp(a, "--roles") == 0) {
      roles_arg = v;
    } else if (strcmp(a, "--interface") == 0) {
      ok = IsIpv4(v);
      snprintf(iface_addr, sizeof iface_addr, "%s", v);
      snprintf(iface_name, sizeof iface_name, "given");
    } else if (strcmp(a, "--peer") == 0) {
      ok = IsIpv4(v);
      snprintf(peer_addr, sizeof peer_addr, "%s", v);
    } else {
      fprintf(stderr, PROGRAM ": unknown option %s\n", a);
      Usage(stderr);
      return 2;
    }
    if (!ok) {
      fprintf(stderr, PROGRAM ": bad value for %s: '%s'\n", a, v);
      return 2;
    }
    ++i;
  }

  if (iface_addr[0] == '\0') {
    if (!FindInterfaceAddress(iface_addr, sizeof iface_addr, iface_name, sizeof iface_name)) {
      /* Only loopback: then Fast DDS announces loopback too, and lo works. */
      snprintf(iface_addr, sizeof iface_addr, "127.0.0.1");
      snprintf(iface_name, sizeof iface_name, "lo");
      fprintf(stderr, PROGRAM ": no non-loopback IPv4 interface is up; using 127.0.0.1\n");
    }
  }
  if (peer_addr[0] == '\0') snprintf(peer_addr, sizeof peer_addr, "%s", iface_addr);
  char config[sizeof kConfigFormat + 2 * INET_ADDRSTRLEN];
  snprintf(config, sizeof config, kConfigFormat, iface_addr, peer_addr);
  if (print_config) {
    printf("%s\n", config);
    return 0;
  }
  if (domain < 0 || run_id == NULL) {
    fprintf(stderr, PROGRAM ": --domain and --run-id are required\n");
    Usage(stderr);
    return 2;
  }

  char roles[MAX_ROLES][ROLE_LEN];
  bool role_seen[MAX_ROLES] = {false};
  int n_roles = 0;
  if (roles_arg != NULL) {
    const char* p = roles_arg;
    while (*p != '\0') {
      const char* comma = strchr(p, ',');
      const size_t len = comma != NULL ? (size_t)(comma - p) : strlen(p);
      if (len == 0 || len >= ROLE_LEN || n_roles == MAX_ROLES) {
        fprintf(stderr, PROGRAM ": bad --roles '%s'\n", roles_arg);
        return 2;
      }
      memcpy(roles[n_roles], p, len);
      roles[n_roles][len] = '\0';
      ++n_roles;
      p += len;
      if (*p == ',') ++p;
    }
  }

  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = OnSignal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  char partition[80];
  snprintf(partition, sizeof partition, "airdrop.%s", run_id);

  const dds_entity_t dom = dds_create_domain((dds_domainid_t)domain, config);
  if (dom < 0) {
    fprintf(stderr, PROGRAM ": dds_create_domain(%ld): %s\n", domain, dds_strretcode(dom));
    return 3;
  }
  int rc = 3;
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, PROGRAM ": dds_create_participant: %s\n", dds_strretcode(participant));
    dds_delete(dom);
    return 3;
  }
  /* The topic and type names must be those of common/dds/topics.h kStatus:
   * idlc names the type "airdrop::msg::ProcessStatus", as fastddsgen does. */
  const dds_entity_t topic =
      dds_create_topic(participant, &airdrop_msg_ProcessStatus_desc, "airdrop/status", NULL, NULL);
  dds_qos_t* sub_qos = dds_create_qos();
  dds_qset_partition1(sub_qos, partition);
  const dds_entity_t subscriber =
      topic < 0 ? topic : dds_create_subscriber(participant, sub_qos, NULL);
  dds_delete_qos(sub_qos);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  /* The type has no key: every writer's samples share one instance, so keep a
   * few per process of a run (the cluster's reader profile keeps 4). */
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);
  const dds_entity_t reader =
      subscriber < 0 ? subscriber : dds_create_reader(subscriber, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, PROGRAM ": creating the airdrop/status reader: %s\n", dds_strretcode(reader));
    goto done;
  }
  dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS);
  const dds_entity_t waitset = dds_create_waitset(participant);
  if (waitset < 0 || dds_waitset_attach(waitset, reader, reader) < 0) {
    fprintf(stderr, PROGRAM ": creating the waitset failed\n");
    goto done;
  }

  fprintf(
      stderr,
      PROGRAM
      ": ready: Cyclone DDS %s, domain %ld, partition %s, topic airdrop/status, interface %s (%s), "
      "peer %s; waiting for %ld sample(s)%s%s, timeout %g s\n",
      DDS_VERSION, domain, partition, iface_addr, iface_name, peer_addr, count,
      n_roles > 0 ? " and roles " : "", n_roles > 0 ? roles_arg : "", timeout_s);

  void* samples[TAKE_MAX] = {NULL};
  dds_sample_info_t infos[TAKE_MAX];
  long received = 0;
  uint32_t max_writers = 0;
  const double start = Seconds();
  for (;;) {
    bool goal = false;
    if (count > 0) {
      goal = received >= count;
      for (int r = 0; r < n_roles; ++r) goal = goal && role_seen[r];
    }
    if (goal) {
      rc = 0;
      break;
    }
    if (g_stop) {
      fprintf(stderr, PROGRAM ": interrupted after %ld sample(s)\n", received);
      rc = count == 0 && received > 0 ? 0 : 130;
      break;
    }
    const double elapsed = Seconds() - start;
    if (timeout_s > 0 && elapsed >= timeout_s) {
      if (count == 0) {
        rc = received > 0 ? 0 : 1;
        if (rc == 0) break;
      }
      dds_subscription_matched_status_t m;
      const bool have_m = dds_get_subscription_matched_status(reader, &m) == DDS_RETCODE_OK;
      fprintf(stderr,
              PROGRAM
              ": timeout after %g s: received %ld of %ld sample(s) on airdrop/status, domain %ld, "
              "partition %s; matched writers now %" PRIu32 " (most at once %" PRIu32 ")",
              timeout_s, received, count, domain, partition, have_m ? m.current_count : 0u,
              max_writers);
      if (n_roles > 0) {
        int missing = 0;
        fprintf(stderr, "; roles missing:");
        for (int r = 0; r < n_roles; ++r) {
          if (!role_seen[r]) {
            fprintf(stderr, " %s", roles[r]);
            ++missing;
          }
        }
        if (missing == 0) fprintf(stderr, " none");
      }
      if (max_writers == 0) {
        fprintf(
            stderr,
            ". No status writer was ever matched: is the run id right, is the cluster running on "
            "this "
            "domain, and is %s the interface its participants announce? (a Cyclone participant on "
            "loopback never matches Fast DDS, which announces only non-loopback addresses)",
            iface_addr);
      }
      fprintf(stderr, "\n");
      rc = 1;
      break;
    }
    double wait_s = 0.2;
    if (timeout_s > 0 && timeout_s - elapsed < wait_s) wait_s = timeout_s - elapsed;
    const dds_return_t woke = dds_waitset_wait(waitset, NULL, 0, DDS_SECS(1) * wait_s);
    if (woke < 0) {
      fprintf(stderr, PROGRAM ": dds_waitset_wait: %s\n", dds_strretcode(woke));
      rc = 3;
      break;
    }
    dds_subscription_matched_status_t m;
    if (dds_get_subscription_matched_status(reader, &m) == DDS_RETCODE_OK &&
        m.current_count > max_writers) {
      max_writers = m.current_count;
      fprintf(stderr, PROGRAM ": matched %" PRIu32 " status writer(s) at %.2f s\n", max_writers,
              Seconds() - start);
    }
    const dds_return_t n = dds_take(reader, samples, infos, TAKE_MAX, TAKE_MAX);
    if (n < 0) {
      fprintf(stderr, PROGRAM ": dds_take: %s\n", dds_strretcode(n));
      rc = 3;
      break;
    }
    for (dds_return_t k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const airdrop_msg_ProcessStatus* s = (const airdrop_msg_ProcessStatus*)samples[k];
      ++received;
      for (int r = 0; r < n_roles; ++r) {
        if (s->role != NULL && strcmp(s->role, roles[r]) == 0) role_seen[r] = true;
      }
      fputs("status process=", stdout);
      PrintClean(s->process);
      fputs(" role=", stdout);
      PrintClean(s->role);
      printf(" index=%" PRIu32 " incarnation=%016" PRIx64 " uptime_s=%.2f steps=%" PRIu64
             " episodes=%" PRIu64 " wins=%" PRIu64 " sent=%" PRIu64 " received=%" PRIu64
             " dropped=%" PRIu64 " rejected=%" PRIu64 " weights=v%" PRIu64 " queue=%" PRIu32
             " table=%" PRIu64 " served=%" PRIu64 " rate=%.1f note=\"",
             s->index, s->incarnation, s->uptime_s, s->steps, s->episodes, s->wins,
             s->transitions_sent, s->transitions_received, s->transitions_dropped,
             s->batches_rejected, s->weight_version, s->queue_depth, s->table_size,
             s->samples_served, s->rate);
      PrintClean(s->note);
      fputs("\"\n", stdout);
    }
    if (n > 0) {
      fflush(stdout);
      dds_return_loan(reader, samples, n);
      memset(samples, 0, sizeof samples); /* the next take loans afresh */
    }
  }
  if (rc == 0) {
    fprintf(stderr, PROGRAM ": done: %ld sample(s) in %.2f s\n", received, Seconds() - start);
  }

done:
  dds_delete(participant);
  dds_delete(dom);
  return rc;
}
