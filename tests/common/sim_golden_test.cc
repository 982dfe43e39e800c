// Golden hashes of the environment: every observation, reward, flag and
// state of 16 environments stepped for 4000 steps, for each task and its
// main variants, and every task's resolved default configuration, against
// the values this code produced when they were recorded. A change of
// common/sim or of the configuration's defaults that is meant to keep the
// numbers must leave every hash as it is.
//
// The episodes' hashes are of floating-point results, so they hold for the
// build they were recorded with: the release preset (-O3 -march=native,
// which fuses a * b + c into multiply-adds) on an x86-64 with FMA, Debian
// 12's compiler and libm. CMake defines AIRDROP_GOLDEN_BUILD for such a
// build; the others (dev's -O0 and the sanitizers' -O1 do not fuse, a
// portable build has no FMA) skip that comparison. The defaults' hashes hold
// everywhere. On a mismatch the test prints every hash: after a change that
// is meant to move the numbers, record those.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "common/base/random.h"
#include "common/config/config.h"
#include "common/sim/drop_planner.h"
#include "common/sim/uav_env.h"

namespace airdrop {
namespace {

class Fnv1a {
 public:
  void Bytes(const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      hash_ = (hash_ ^ p[i]) * 0x100000001b3ULL;
    }
  }
  template <typename T>
  void Value(const T& value) {
    Bytes(&value, sizeof(value));
  }
  template <typename T>
  void Values(const std::vector<T>& values) {
    Bytes(values.data(), values.size() * sizeof(T));
  }
  uint64_t hash() const { return hash_; }

 private:
  uint64_t hash_ = 0xcbf29ce484222325ULL;
};

// Field by field: the struct's padding is not part of the state.
void HashState(const UavState& s, Fnv1a* h) {
  for (double v : {s.x, s.z, s.psi, s.ns, s.target_x, s.target_z, s.wind_x, s.wind_z, s.wind_mean_x,
                   s.wind_mean_z, s.gust_x, s.gust_z, s.psi_run}) {
    h->Value(v);
  }
  h->Value(s.steps);
}

// Everything VecEnv produces for `p` under a fixed action rule: slots 0-3
// steer (drop: the Dubins planner; else proportionally to the heading
// error, so they win), the others switch every 64 steps between uniform
// random, bang-bang, proportional and half-proportional actions, with an
// occasional NaN. The value bounds and the shaping potential are hashed too.
uint64_t HashEpisodes(const EnvParams& p) {
  constexpr int kEnvs = 16;
  constexpr int kSteps = 4000;
  constexpr uint64_t kSeed = 20240611;
  VecEnv env(p, kEnvs);
  const int dim = env.obs_dim();
  Fnv1a h;
  h.Value(dim);
  const ValueBounds bounds = ValueBoundsOf(p);
  h.Values(bounds.obs_lo);
  h.Values(bounds.obs_hi);
  h.Value(bounds.reward_lo);
  h.Value(bounds.reward_hi);

  uint64_t episode = 0;
  for (int i = 0; i < kEnvs; ++i) {
    env.Reset(i, kSeed, episode++);
    HashState(env.state(i), &h);
  }
  const bool drop = p.task == config::DROP;
  const int heading_row = p.task == config::TURN_ROUND ? 0 : 1;
  const DubinsDropPlanner planner(p, {});
  Rng rng(kSeed, 1);
  std::vector<float> obs(static_cast<size_t>(kEnvs * dim));
  std::vector<float> actions(kEnvs);
  StepOutput out;
  for (int t = 0; t < kSteps; ++t) {
    env.Observe(obs.data());
    h.Values(obs);
    for (int i = 0; i < kEnvs; ++i) {
      const float* column = obs.data() + static_cast<ptrdiff_t>(i) * dim;
      const double uniform = rng.Uniform(-1.0, 1.0);  // drawn every step: a fixed stream
      const double proportional = std::clamp(3.0 * column[heading_row], -1.0, 1.0);
      const int rule = i < 4 ? 4 : (t / 64 + i) % 4;
      double a = 0;
      switch (rule) {
        case 0:
          a = uniform;
          break;
        case 1:
          a = uniform < 0.0 ? -1.0 : 1.0;
          break;
        case 2:
          a = proportional;
          break;
        case 3:
          a = 0.5 * proportional;
          break;
        default:
          a = drop ? planner.Action(column) : proportional;
          break;
      }
      if (i == 5 && t % 997 == 0) a = std::nan("");
      actions[static_cast<size_t>(i)] = static_cast<float>(a);
    }
    env.Step(actions.data(), &out);
    h.Values(out.next_obs);
    h.Values(out.reward);
    h.Values(out.terminal);
    h.Values(out.done);
    h.Values(out.outcome);
    for (int i = 0; i < kEnvs; ++i) {
      HashState(env.state(i), &h);
      if (t % 8 == 0) h.Value(ShapingPotential(env.state(i), p));
      if (out.done[static_cast<size_t>(i)]) {
        env.Reset(i, kSeed, episode++);
        HashState(env.state(i), &h);
      }
    }
  }
  h.Value(env.nan_actions());
  h.Value(episode);
  return h.hash();
}

struct Variant {
  const char* name;
  config::Task task;
  std::vector<std::string> overrides;
  uint64_t hash;
};

const std::vector<Variant>& Variants() {
  static const std::vector<Variant> variants = {
      {"turn_round_pbrs", config::TURN_ROUND, {}, 0x3e6addeb09a4c030ULL},
      {"turn_round_paper", config::TURN_ROUND, {"reward.mode=paper"}, 0xd71380cec82276b8ULL},
      {"turn_round_edges_smoothness",
       config::TURN_ROUND,
       {"env.observe_edges=true", "reward.w_smoothness=0.1", "reward.out_of_bounds_penalty=2"},
       0x98d4c977d37930c9ULL},
      {"guidance_pbrs", config::GUIDANCE, {}, 0xf4458b93427f5c25ULL},
      {"guidance_paper", config::GUIDANCE, {"reward.mode=paper"}, 0x9aebae8e689ac34aULL},
      {"guidance_edges", config::GUIDANCE, {"env.observe_edges=true"}, 0x2f5fe0a357f4ca67ULL},
      {"guidance_wind_gusts",
       config::GUIDANCE,
       {"env.wind_max_mps=12", "env.wind_gusts=true"},
       0xf260eda118c8cd13ULL},
      {"drop_progress_planner_row", config::DROP, {}, 0xab7f5547cf0156e6ULL},
      {"drop_progress_no_planner_row",
       config::DROP,
       {"env.observe_planner=false"},
       0x9be1362325c3a69fULL},
      {"drop_pbrs_aim_point",
       config::DROP,
       {"reward.mode=pbrs", "reward.w_heading=0.5", "reward.w_distance=0.5",
        "reward.w_manoeuvre=0.5"},
       0xfc07732f358b0efaULL},
      {"drop_pbrs_planner_path",
       config::DROP,
       {"reward.mode=pbrs", "reward.w_heading=0.5", "reward.w_distance=0.5",
        "reward.w_manoeuvre=0.5", "reward.planner_path=true"},
       0x3dbc004a175aed27ULL},
      {"drop_wind_gusts", config::DROP, {"env.wind_gusts=true"}, 0x5de15a5362a85cedULL},
      {"drop_edges", config::DROP, {"env.observe_edges=true"}, 0x8379f5b105ad13c1ULL},
  };
  return variants;
}

// The default configuration of each task and reward mode, serialised.
struct DefaultsCase {
  config::Task task;
  config::RewardMode mode;  // REWARD_MODE_UNSPECIFIED: the task's own
  uint64_t hash;
};

const std::vector<DefaultsCase>& DefaultsCases() {
  static const std::vector<DefaultsCase> cases = {
      {config::TASK_UNSPECIFIED, config::REWARD_MODE_UNSPECIFIED, 0xf2e74f601c352493ULL},
      {config::TURN_ROUND, config::REWARD_MODE_UNSPECIFIED, 0x54d52146e6ee6b74ULL},
      {config::TURN_ROUND, config::PAPER, 0xdf3659a6a53e6997ULL},
      {config::TURN_ROUND, config::PROGRESS, 0x42adf39d7ce99c01ULL},
      {config::GUIDANCE, config::REWARD_MODE_UNSPECIFIED, 0xf048848ed4e5fcb9ULL},
      {config::GUIDANCE, config::PAPER, 0xf616ad679acee119ULL},
      {config::DROP, config::REWARD_MODE_UNSPECIFIED, 0x6689aa279f50abe1ULL},
      {config::DROP, config::PBRS, 0xf2ed741174b3ffb0ULL},
      {config::DROP, config::PAPER, 0x59c30ed46ea930fdULL},
  };
  return cases;
}

// Whether this is the kind of build the episodes' hashes were recorded with
// (see the top of the file).
constexpr bool kRecordedBuild =
#if defined(AIRDROP_GOLDEN_BUILD) && defined(__x86_64__) && defined(__FMA__)
    true;
#else
    false;
#endif

TEST(VecEnv, EpisodesMatchTheirRecordedHashes) {
  if (!kRecordedBuild) {
    GTEST_SKIP() << "the hashes are recorded for the release preset on an x86-64 with FMA";
  }
  bool all_match = true;
  std::string table;
  for (const Variant& v : Variants()) {
    const StatusOr<config::RunConfig> cfg = config::BuildConfig("", v.task, v.overrides);
    ASSERT_TRUE(cfg.ok()) << v.name << ": " << cfg.status().message();
    const uint64_t hash = HashEpisodes(EnvParams::FromConfig(*cfg));
    EXPECT_EQ(hash, v.hash) << v.name;
    all_match = all_match && hash == v.hash;
    char line[128];
    std::snprintf(line, sizeof(line), "  %-30s 0x%016llxULL\n", v.name,
                  static_cast<unsigned long long>(hash));
    table += line;
  }
  if (!all_match) std::printf("This build's hashes:\n%s", table.c_str());
}

TEST(ConfigDefaults, EveryTasksDefaultsMatchTheirRecordedHashes) {
  std::string table;
  bool all_match = true;
  for (const DefaultsCase& c : DefaultsCases()) {
    config::RunConfig cfg;
    cfg.set_task(c.task);
    if (c.mode != config::REWARD_MODE_UNSPECIFIED) cfg.mutable_reward()->set_mode(c.mode);
    config::ResolveDefaults(&cfg);
    Fnv1a h;
    const std::string bytes = cfg.SerializeAsString();
    h.Bytes(bytes.data(), bytes.size());
    EXPECT_EQ(h.hash(), c.hash) << config::TaskName(c.task) << " "
                                << config::RewardModeName(c.mode);
    all_match = all_match && h.hash() == c.hash;
    char line[128];
    std::snprintf(line, sizeof(line), "  %s %s 0x%016llxULL\n", config::TaskName(c.task).c_str(),
                  config::RewardModeName(c.mode).c_str(),
                  static_cast<unsigned long long>(h.hash()));
    table += line;
  }
  if (!all_match) std::printf("This build's hashes:\n%s", table.c_str());
}

}  // namespace
}  // namespace airdrop
