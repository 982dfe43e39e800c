#include "common/config/config.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "common/config/config_validate.h"
#include "common/sim/tasks.h"
#include "common/sim/uav_env.h"

namespace airdrop::config {
namespace {

using ::google::protobuf::util::MessageDifferencer;

// Writes `contents` to a file named after the running test and returns its path.
std::string WriteTempFile(const std::string& contents) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string path = ::testing::TempDir() + "airdrop_config_" + info->test_suite_name() + "_" +
                     info->name() + ".txt";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << contents;
  return path;
}

// The observation size of `task` with the optional rows on or off
// (common/sim/tasks.h).
int ObservationDim(Task task, bool observe_edges, bool observe_planner = false) {
  EnvParams p;
  p.task = task;
  p.observe_edges = observe_edges;
  p.observe_planner = observe_planner;
  return ObservationSize(p);
}

// Substring check with a readable failure (gtest only, no gmock).
::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << "\"" << text << "\"\n  does not contain \"" << part << "\"";
}

std::vector<int32_t> Sizes(const google::protobuf::RepeatedField<int32_t>& field) {
  return {field.begin(), field.end()};
}

// The message of a Validate() failure for DefaultConfig(task) with `assignments` applied.
std::string ValidationError(Task task, const std::vector<std::string>& assignments) {
  RunConfig cfg = DefaultConfig(task);
  for (const std::string& assignment : assignments) {
    const Status applied = ApplyOverride(&cfg, assignment);
    EXPECT_TRUE(applied.ok()) << assignment << ": " << applied.message();
  }
  const Status status = Validate(cfg);
  EXPECT_FALSE(status.ok());
  return status.message();
}

// Every singular field set, every repeated field non-empty, recursively.
void ExpectFullySet(const google::protobuf::Message& message, const std::string& prefix) {
  const auto* type = message.GetDescriptor();
  const auto* reflection = message.GetReflection();
  for (int i = 0; i < type->field_count(); ++i) {
    const auto* field = type->field(i);
    const std::string path = prefix + field->name();
    if (field->is_repeated()) {
      EXPECT_GT(reflection->FieldSize(message, field), 0) << path;
      continue;
    }
    EXPECT_TRUE(reflection->HasField(message, field)) << path;
    if (field->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE) {
      ExpectFullySet(reflection->GetMessage(message, field), path + ".");
    }
  }
}

// ---------------------------------------------------------------------------
// Defaults.

TEST(ConfigDefaults, SharedValuesMatchSpec) {
  for (const Task task : {TURN_ROUND, GUIDANCE, DROP}) {
    const RunConfig cfg = DefaultConfig(task);
    EXPECT_EQ(cfg.task(), task);
    EXPECT_EQ(cfg.env().airspace_size_m(), 100000.0);
    EXPECT_EQ(cfg.env().speed_mps(), 200.0);
    EXPECT_EQ(cfg.env().ny_max_g(), 3.0);
    EXPECT_EQ(cfg.env().gravity_mps2(), 9.81);
    EXPECT_EQ(cfg.env().step_s(), 0.5);
    EXPECT_EQ(cfg.env().win_heading_deg(), 1.0);
    EXPECT_EQ(cfg.env().turn_round_min_target_m(), 10000.0);
    EXPECT_EQ(cfg.env().drop_radius_m(), 200.0);
    EXPECT_EQ(cfg.env().guidance_min_range_m(), 5000.0);
    EXPECT_EQ(cfg.env().guidance_max_range_m(), 60000.0);
    EXPECT_EQ(cfg.reward().win_reward(), 1.0);
    EXPECT_EQ(cfg.agent().actor_lr(), 1e-4);
    EXPECT_EQ(cfg.agent().critic_lr(), 1e-3);
    EXPECT_EQ(cfg.agent().gamma(), 0.99);
    EXPECT_EQ(cfg.agent().tau(), 0.005);
    EXPECT_EQ(cfg.agent().twin_critics(), task != TURN_ROUND);  // README, "Stable guidance"
    EXPECT_EQ(cfg.agent().policy_delay(), 1);
    EXPECT_EQ(cfg.agent().target_noise(), 0.0);
    EXPECT_EQ(cfg.agent().grad_clip_norm(), 0.0);
    EXPECT_EQ(cfg.agent().reward_scale(), 1.0);
    EXPECT_EQ(cfg.noise().kappa(), 0.15);
    EXPECT_EQ(cfg.noise().mu(), 0.0);
    EXPECT_EQ(cfg.noise().sigma(), 0.2);
    EXPECT_EQ(cfg.noise().dt(), 1.0);
    EXPECT_TRUE(cfg.replay().prioritized());
    EXPECT_EQ(cfg.replay().alpha(), 0.5);
    EXPECT_EQ(cfg.replay().beta0(), 0.4);
    EXPECT_EQ(cfg.replay().beta_increment(), 1e-4);
    EXPECT_EQ(cfg.replay().priority_eps(), 1e-4);
    EXPECT_EQ(cfg.eval().episodes(), 1000);
    EXPECT_EQ(cfg.schedule().envs_per_actor(), 1);
    // spec §6: gusts off, OU kappa 0.1 and sigma 1 m/s when on; 10 degrees.
    EXPECT_FALSE(cfg.env().wind_gusts());
    EXPECT_EQ(cfg.env().wind_gust_kappa(), 0.1);
    EXPECT_EQ(cfg.env().wind_gust_sigma_mps(), 1.0);
    EXPECT_EQ(cfg.env().wind_gust_max_mps(), 10.0);
    EXPECT_EQ(cfg.env().run_in_tolerance_deg(), 10.0);
    EXPECT_EQ(cfg.reward().run_in_leg_m(), 8000.0);
    EXPECT_EQ(cfg.env().wind_min_mps(), 0.0);
    EXPECT_EQ(cfg.env().wind_max_mps(), task == DROP ? 15.0 : 0.0);  // no wind in spec §2
  }
}

TEST(ConfigDefaults, TurnRoundTaskValuesMatchSpec) {
  const RunConfig cfg = DefaultConfig(TURN_ROUND);
  EXPECT_EQ(cfg.env().max_steps(), 300);
  EXPECT_EQ(cfg.schedule().episodes(), 1000);
  EXPECT_EQ(cfg.replay().learn_every(), 32);
  EXPECT_EQ(cfg.replay().batch_size(), 32);
  EXPECT_EQ(cfg.replay().capacity(), 5000);
  EXPECT_EQ(cfg.replay().min_size(), 32);
  EXPECT_EQ(cfg.replay().samples_per_insert_tolerance(), 512.0);
  EXPECT_EQ(cfg.agent().action_repeat(), 1);  // the paper: decide every step
  EXPECT_EQ(Sizes(cfg.agent().actor_hidden()), (std::vector<int32_t>{32, 64}));
  EXPECT_EQ(Sizes(cfg.agent().critic_hidden()), (std::vector<int32_t>{32, 64}));
  EXPECT_EQ(cfg.reward().mode(), PBRS);
  EXPECT_EQ(cfg.reward().w_heading(), 0.25);  // chosen by MC win rate (README)
  EXPECT_EQ(cfg.reward().w_manoeuvre(), 0.25);
  EXPECT_EQ(cfg.reward().w_distance(), 0.0);
}

TEST(ConfigDefaults, GuidanceTaskValuesMatchSpec) {
  const RunConfig cfg = DefaultConfig(GUIDANCE);
  EXPECT_EQ(cfg.env().max_steps(), 1000);
  EXPECT_EQ(cfg.schedule().episodes(), 6000);
  EXPECT_EQ(cfg.replay().learn_every(), 64);
  EXPECT_EQ(cfg.replay().batch_size(), 64);
  EXPECT_EQ(cfg.replay().capacity(), 10000);
  EXPECT_EQ(cfg.replay().min_size(), 64);
  EXPECT_EQ(cfg.replay().samples_per_insert_tolerance(), 1024.0);
  EXPECT_EQ(cfg.agent().action_repeat(), 1);
  EXPECT_EQ(Sizes(cfg.agent().actor_hidden()), (std::vector<int32_t>{32, 64, 64}));
  EXPECT_EQ(Sizes(cfg.agent().critic_hidden()), (std::vector<int32_t>{32, 64, 64, 64}));
  EXPECT_EQ(cfg.reward().mode(), PBRS);
  EXPECT_EQ(cfg.reward().w_distance(), 0.5);
  EXPECT_EQ(cfg.reward().w_manoeuvre(), 0.5);
  EXPECT_EQ(cfg.reward().w_heading(), 0.5);
}

// spec §6: wider networks; progress along the planner's path; action repeat
// 4; more updates per step and a larger replay (config_defaults.cc).
TEST(ConfigDefaults, DropTaskValues) {
  const RunConfig cfg = DefaultConfig(DROP);
  EXPECT_EQ(cfg.env().max_steps(), 1500);
  EXPECT_EQ(cfg.env().guidance_min_range_m(), 5000.0);  // starts as guidance
  EXPECT_EQ(cfg.env().guidance_max_range_m(), 60000.0);
  EXPECT_EQ(cfg.env().drop_radius_m(), 200.0);
  EXPECT_EQ(cfg.schedule().episodes(), 3000);
  EXPECT_EQ(cfg.schedule().validate_every_episodes(), 100);
  EXPECT_EQ(cfg.replay().learn_every(), 2);  // per 4-step transition
  EXPECT_EQ(cfg.replay().batch_size(), 64);
  EXPECT_EQ(cfg.replay().capacity(), 100000);
  EXPECT_EQ(cfg.agent().action_repeat(), 4);
  EXPECT_EQ(cfg.env().max_steps() % cfg.agent().action_repeat(), 0);
  EXPECT_EQ(Sizes(cfg.agent().actor_hidden()), (std::vector<int32_t>{64, 64, 64}));
  EXPECT_EQ(Sizes(cfg.agent().critic_hidden()), (std::vector<int32_t>{64, 128, 128, 64}));
  EXPECT_TRUE(cfg.agent().twin_critics());
  EXPECT_EQ(cfg.reward().mode(), PROGRESS);
  EXPECT_EQ(cfg.reward().w_heading(), 0.0);
  EXPECT_EQ(cfg.reward().w_distance(), 0.01);
  EXPECT_EQ(cfg.reward().w_manoeuvre(), 0.0);
  EXPECT_FALSE(cfg.reward().planner_path());
  EXPECT_TRUE(cfg.env().observe_planner());
  EXPECT_FALSE(DefaultConfig(GUIDANCE).env().observe_planner());
  EXPECT_FALSE(DefaultConfig(TURN_ROUND).env().observe_planner());
  EXPECT_EQ(ObservationSize(EnvParams::FromConfig(cfg)), 8);
  EXPECT_EQ(ObservationDim(DROP, false), 7);
  EXPECT_EQ(ObservationDim(DROP, true), 10);
  EXPECT_EQ(ObservationDim(DROP, false, true), 8);
  EXPECT_EQ(ObservationDim(DROP, true, true), 11);
}

// A policy or checkpoint saved before agent.action_repeat existed has no
// such field: it was trained deciding every step, and is read so, not with
// drop's default of 4 (ResolveDefaults fills only configurations being
// built; saved ones are read as they are).
TEST(ConfigDefaults, SavedConfigWithoutActionRepeatDecidesEveryStep) {
  RunConfig saved = DefaultConfig(DROP);
  saved.mutable_agent()->clear_action_repeat();
  std::string text;
  ASSERT_TRUE(google::protobuf::TextFormat::PrintToString(saved, &text));
  RunConfig read;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &read));
  ASSERT_FALSE(read.agent().has_action_repeat());
  EXPECT_EQ(read.agent().action_repeat(), 1);
  EXPECT_TRUE(Validate(read).ok()) << Validate(read).message();
  EXPECT_EQ(DefaultConfig(DROP).agent().action_repeat(), 4);
}

// Likewise a drop policy saved before env.observe_planner existed reads
// the seven rows it was trained on.
TEST(ConfigDefaults, SavedDropConfigWithoutObservePlannerReadsSevenRows) {
  RunConfig saved = DefaultConfig(DROP);
  saved.mutable_env()->clear_observe_planner();
  std::string text;
  ASSERT_TRUE(google::protobuf::TextFormat::PrintToString(saved, &text));
  ASSERT_EQ(text.find("observe_planner"), std::string::npos);
  RunConfig read;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &read));
  EXPECT_FALSE(read.env().observe_planner());
  EXPECT_EQ(ObservationSize(EnvParams::FromConfig(read)), 7);
  EXPECT_TRUE(Validate(read).ok()) << Validate(read).message();
}

TEST(ConfigDefaults, EveryFieldIsSetAndValid) {
  for (const Task task : {TURN_ROUND, GUIDANCE, DROP}) {
    const RunConfig cfg = DefaultConfig(task);
    ExpectFullySet(cfg, "");
    const Status status = Validate(cfg);
    EXPECT_TRUE(status.ok()) << status.message();
  }
}

TEST(ConfigDefaults, EmptyConfigResolvesToTurnRound) {
  RunConfig cfg;
  ResolveDefaults(&cfg);
  EXPECT_TRUE(MessageDifferencer::Equals(cfg, DefaultConfig(TURN_ROUND)));
}

TEST(ConfigDefaults, ResolveKeepsSetFieldsAndDerivesFromBatchSize) {
  RunConfig cfg;
  cfg.set_task(GUIDANCE);
  cfg.mutable_env()->set_speed_mps(150.0);
  cfg.mutable_replay()->set_batch_size(128);
  cfg.mutable_reward()->set_w_heading(0.25);
  cfg.mutable_agent()->add_actor_hidden(16);
  ResolveDefaults(&cfg);
  EXPECT_EQ(cfg.env().speed_mps(), 150.0);
  EXPECT_EQ(cfg.replay().batch_size(), 128);
  EXPECT_EQ(cfg.replay().min_size(), 128);
  EXPECT_EQ(cfg.replay().samples_per_insert_tolerance(), 2048.0);
  EXPECT_EQ(cfg.reward().w_heading(), 0.25);
  EXPECT_EQ(Sizes(cfg.agent().actor_hidden()), (std::vector<int32_t>{16}));
  EXPECT_EQ(cfg.replay().capacity(), 10000);  // Still the guidance default.
}

TEST(ConfigDefaults, UnspecifiedTaskFailsValidation) {
  const Status status = Validate(DefaultConfig(TASK_UNSPECIFIED));
  ASSERT_FALSE(status.ok());
  EXPECT_TRUE(Contains(status.message(), "task must be turn_round, guidance or drop"));
}

// ---------------------------------------------------------------------------
// Loading files.

TEST(ConfigFile, LoadsValuesAndLeavesTheRestUnset) {
  const std::string path = WriteTempFile(
      "# a comment\n"
      "task: GUIDANCE\n"
      "seed: 42\n"
      "agent { actor_lr: 3e-4 critic_hidden: [128, 128] }\n"
      "replay { prioritized: false }\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->task(), GUIDANCE);
  EXPECT_EQ(cfg->seed(), 42u);
  EXPECT_EQ(cfg->agent().actor_lr(), 3e-4);
  EXPECT_EQ(Sizes(cfg->agent().critic_hidden()), (std::vector<int32_t>{128, 128}));
  EXPECT_FALSE(cfg->replay().prioritized());
  EXPECT_FALSE(cfg->agent().has_critic_lr());
  EXPECT_FALSE(cfg->has_env());
}

TEST(ConfigFile, UnknownFieldIsNamedWithFileLineAndColumn) {
  const std::string path = WriteTempFile("seed: 3\nagent {\n  actr_lr: 1e-4\n}\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(), path + ":3:3: unknown field \"agent.actr_lr\"");
}

TEST(ConfigFile, UnknownTopLevelFieldIsNamed) {
  const std::string path = WriteTempFile("sede: 3\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(), path + ":1:1: unknown field \"sede\"");
}

TEST(ConfigFile, BadEnumValueIsNamedOnItsOwnLine) {
  // Protobuf's parser notices the bad value only at the next token, two lines
  // later; the schema check names it where it is.
  const std::string path = WriteTempFile("reward {\n  mode: PBSR  # typo\n\n}\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(
      cfg.status().message(),
      path + ":2:9: bad value \"PBSR\" for reward.mode (enum RewardMode: PAPER, PBRS, PROGRESS)");
}

TEST(ConfigFile, MalformedValueNamesFileLineColumnFieldAndType) {
  const std::string path = WriteTempFile("seed: 1\nagent { actor_lr: abc }\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(), path + ":2:19: bad value \"abc\" for agent.actor_lr (double)");
}

TEST(ConfigFile, ValuesOutsideTheirTypeAreNamed) {
  struct Case {
    std::string text;
    std::string expected;  // after "<path>:"
  };
  const std::vector<Case> cases = {
      {"replay { batch_size: 3000000000 }",
       "1:22: bad value \"3000000000\" for replay.batch_size (int32)"},
      {"replay { batch_size: 1.5 }", "1:22: bad value \"1.5\" for replay.batch_size (int32)"},
      {"seed: -1", "1:7: bad value \"-1\" for seed (uint64)"},
      {"replay { prioritized: maybe }", "1:23: bad value \"maybe\" for replay.prioritized (bool)"},
      {"replay { prioritized: 2 }", "1:23: bad value \"2\" for replay.prioritized (bool)"},
      {"agent { critic_hidden: [64, 6.5] }",
       "1:29: bad value \"6.5\" for agent.critic_hidden (list of int32)"},
      {"task: 7", "1:7: bad value \"7\" for task (enum Task: TURN_ROUND, GUIDANCE, DROP)"},
      {"reward { mode: pbrs }",
       "1:16: bad value \"pbrs\" for reward.mode (enum RewardMode: PAPER, PBRS, PROGRESS)"},
      {"agent { actor_lr: \"0.1\" }", "1:19: bad value \"\"0.1\"\" for agent.actor_lr (double)"},
  };
  for (const Case& c : cases) {
    const std::string path = WriteTempFile(c.text + "\n");
    const StatusOr<RunConfig> cfg = LoadConfigFile(path);
    ASSERT_FALSE(cfg.ok()) << c.text;
    EXPECT_EQ(cfg.status().message(), path + ":" + c.expected) << c.text;
  }
}

TEST(ConfigFile, ReportsEveryProblemOfTheFile) {
  const std::string path = WriteTempFile(
      "agent {\n"
      "\tactr_lr: 1e-4\n"  // a tab: the column counts bytes
      "  critic_hidden: [64, x]\n"
      "}\n"
      "shedule { episodes: 3 }\n"
      "seed: 1\n"
      "seed: 2\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(),
            path + ":2:2: unknown field \"agent.actr_lr\"; " + path +
                ":3:23: bad value \"x\" for agent.critic_hidden (list of int32); " + path +
                ":5:1: unknown field \"shedule\"; " + path +
                ":7:1: seed is set twice (first on line 6)");
}

TEST(ConfigFile, UnterminatedSectionNamesTheSectionAndWhereItOpened) {
  const std::string path = WriteTempFile("agent {\n  actor_lr: 1e-4\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(), path +
                                        ":3:1: end of file inside section \"agent\" (opened at " +
                                        path + ":1:7): missing \"}\"");
}

TEST(ConfigFile, MissingValueAtTheEndIsNamed) {
  const std::string path = WriteTempFile("agent { actor_lr:");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(),
            path + ":1:18: end of file where the value of agent.actor_lr should be");
}

TEST(ConfigFile, DuplicateFieldNamesBothLines) {
  const std::string path = WriteTempFile("seed: 1\nseed: 2\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(), path + ":2:1: seed is set twice (first on line 1)");
}

TEST(ConfigFile, DuplicateSectionIsNamed) {
  const std::string path = WriteTempFile("agent { actor_lr: 1e-4 }\nagent { critic_lr: 1e-3 }\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(), path + ":2:1: agent is set twice (first on line 1)");
}

TEST(ConfigFile, OtherSyntaxErrorsKeepFileLineAndColumn) {
  // Not a field or value problem: the parser's own words, at its position.
  const std::string path = WriteTempFile("seed: 1\nagent { actor_lr 1e-4 }\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_TRUE(Contains(cfg.status().message(), path + ":2:18: text format: "));
}

// The schema check must not refuse what protobuf's text format accepts.
TEST(ConfigFile, AcceptsEveryTextFormatSpellingOfAValue) {
  const std::string path = WriteTempFile(
      "task: 2  # GUIDANCE by number\n"
      "seed: 0x10;\n"
      "agent: < actor_lr: 1e-4, critic_lr: 2f critic_hidden: [] actor_hidden: 16\n"
      "         actor_hidden: 8 gamma: .5 >\n"
      "noise { mu: -inf sigma: NaN }\n"
      "replay { prioritized: t alpha: 1 }\n"
      "reward: { mode: PAPER }\n"
      "eval {}\n");
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->task(), GUIDANCE);
  EXPECT_EQ(cfg->seed(), 16u);
  EXPECT_EQ(cfg->agent().critic_lr(), 2.0);
  EXPECT_EQ(Sizes(cfg->agent().actor_hidden()), (std::vector<int32_t>{16, 8}));
  EXPECT_EQ(cfg->agent().critic_hidden_size(), 0);
  EXPECT_EQ(cfg->agent().gamma(), 0.5);
  EXPECT_TRUE(std::isinf(cfg->noise().mu()));
  EXPECT_TRUE(std::isnan(cfg->noise().sigma()));
  EXPECT_TRUE(cfg->replay().prioritized());
  EXPECT_EQ(cfg->reward().mode(), PAPER);
  EXPECT_TRUE(cfg->has_eval());
}

// Random files, valid and not, from the schema's fields and a pool of value
// spellings: LoadConfigFile accepts exactly what protobuf's parser accepts,
// and reads the same message.
TEST(ConfigFile, AcceptsExactlyWhatTheParserAccepts) {
  namespace pb = google::protobuf;
  const std::vector<std::string> values = {"1",
                                           "-1",
                                           "0",
                                           "1.5",
                                           "-2.5e-3",
                                           ".5",
                                           "0x10",
                                           "017",
                                           "1f",
                                           "1.5f",
                                           "inf",
                                           "-inf",
                                           "Infinity",
                                           "nan",
                                           "-nan",
                                           "t",
                                           "f",
                                           "true",
                                           "False",
                                           "TRUE",
                                           "-true",
                                           "abc",
                                           "\"s\"",
                                           "'q' \"r\"",
                                           "PAPER",
                                           "PBRS",
                                           "-PAPER",
                                           "GUIDANCE",
                                           "TURN_ROUND",
                                           "2",
                                           "-2",
                                           "7",
                                           "2147483647",
                                           "2147483648",
                                           "-2147483648",
                                           "-2147483649",
                                           "3000000000",
                                           "18446744073709551615",
                                           "18446744073709551616",
                                           "[1, 2]",
                                           "[]",
                                           "[1,]",
                                           "[PAPER]",
                                           "[1.5, -3]",
                                           "{}",
                                           "-",
                                           "",
                                           ":",
                                           "}"};
  std::mt19937 rng(20261216);
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % n); };
  std::function<std::string(const pb::Descriptor*, int)> field = [&](const pb::Descriptor* type,
                                                                     int depth) {
    const bool unknown = pick(12) == 0;
    const pb::FieldDescriptor* f =
        unknown ? nullptr : type->field(static_cast<int>(pick(type->field_count())));
    std::string text = unknown ? "bogus" : f->name();
    if ((unknown && pick(2) == 0) ||
        (f != nullptr && f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE)) {
      const char* opening[] = {" {", ": {", " <", ": <", " [", ""};
      const size_t o = pick(6);
      text += opening[o];
      const int n = static_cast<int>(pick(4));
      for (int i = 0; i < n && f != nullptr && depth < 2; ++i) {
        text += ' ';
        text += field(f->message_type(), depth + 1);
      }
      if (pick(20) != 0) text += o < 2 ? " }" : o < 4 ? " >" : " ]";
    } else {
      text += pick(10) == 0 ? " " : ": ";
      text += values[pick(values.size())];
    }
    const char* separators[] = {"", ",", ";", "\n", " ", "  # comment\n"};
    return text + separators[pick(6)];
  };
  int accepted = 0;
  for (int i = 0; i < 1000; ++i) {
    std::string text;
    const int n = static_cast<int>(pick(5));
    for (int j = 0; j < n; ++j) text += field(RunConfig::descriptor(), 0) + "\n";
    pb::TextFormat::Parser parser;
    struct Quiet : pb::io::ErrorCollector {
      void AddError(int, pb::io::ColumnNumber, const std::string&) override {}
    } quiet;
    parser.RecordErrorsTo(&quiet);
    RunConfig expected;
    const bool parses = parser.ParseFromString(text, &expected);
    const StatusOr<RunConfig> loaded = LoadConfigFile(WriteTempFile(text));
    ASSERT_EQ(loaded.ok(), parses) << text << "\n" << loaded.status().message();
    if (parses) {
      ++accepted;
      // Bytes, not MessageDifferencer: nan != nan.
      EXPECT_EQ(loaded->SerializeAsString(), expected.SerializeAsString()) << text;
    }
  }
  EXPECT_GT(accepted, 100);  // Both kinds were tried.
}

TEST(ConfigFile, MissingFileIsNamed) {
  std::string path = ::testing::TempDir() + "airdrop_config_does_not_exist.txt";
  const StatusOr<RunConfig> cfg = LoadConfigFile(path);
  ASSERT_FALSE(cfg.ok());
  EXPECT_TRUE(Contains(cfg.status().message(), path));
  EXPECT_TRUE(Contains(cfg.status().message(), "No such file"));
}

// ---------------------------------------------------------------------------
// Overrides.

TEST(ConfigOverride, SetsDoubleBoolEnumRepeatedAndIntegerFields) {
  RunConfig cfg = DefaultConfig(GUIDANCE);
  const std::vector<std::string> assignments = {
      "agent.actor_lr=3e-4",
      "replay.prioritized=false",
      "reward.mode=pbrs",
      "agent.critic_hidden=64,64",
      "seed=7",
      "eval.seed=18446744073709551615",
      "replay.batch_size= 128 ",
      "noise.mu=-0.5",
  };
  for (const std::string& assignment : assignments) {
    const Status status = ApplyOverride(&cfg, assignment);
    ASSERT_TRUE(status.ok()) << assignment << ": " << status.message();
  }
  EXPECT_EQ(cfg.agent().actor_lr(), 3e-4);
  EXPECT_FALSE(cfg.replay().prioritized());
  EXPECT_EQ(cfg.reward().mode(), PBRS);
  EXPECT_EQ(Sizes(cfg.agent().critic_hidden()), (std::vector<int32_t>{64, 64}));
  EXPECT_EQ(cfg.seed(), 7u);
  EXPECT_EQ(cfg.eval().seed(), 18446744073709551615u);
  EXPECT_EQ(cfg.replay().batch_size(), 128);
  EXPECT_EQ(cfg.noise().mu(), -0.5);
}

TEST(ConfigOverride, EnumAndBoolNamesAreCaseInsensitive) {
  RunConfig cfg;
  for (const char* name : {"guidance", "GUIDANCE", "Guidance"}) {
    cfg.set_task(TURN_ROUND);
    ASSERT_TRUE(ApplyOverride(&cfg, std::string("task=") + name).ok()) << name;
    EXPECT_EQ(cfg.task(), GUIDANCE) << name;
  }
  ASSERT_TRUE(ApplyOverride(&cfg, "task=turn_round").ok());
  EXPECT_EQ(cfg.task(), TURN_ROUND);
  ASSERT_TRUE(ApplyOverride(&cfg, "reward.mode=Paper").ok());
  EXPECT_EQ(cfg.reward().mode(), PAPER);
  ASSERT_TRUE(ApplyOverride(&cfg, "agent.twin_critics=TRUE").ok());
  EXPECT_TRUE(cfg.agent().twin_critics());
  ASSERT_TRUE(ApplyOverride(&cfg, "agent.twin_critics=0").ok());
  EXPECT_FALSE(cfg.agent().twin_critics());
}

TEST(ConfigOverride, EmptyListRestoresTheTaskDefault) {
  RunConfig cfg;
  cfg.mutable_agent()->add_actor_hidden(7);
  ASSERT_TRUE(ApplyOverride(&cfg, "agent.actor_hidden=").ok());
  EXPECT_EQ(cfg.agent().actor_hidden_size(), 0);
  ResolveDefaults(&cfg);
  EXPECT_EQ(Sizes(cfg.agent().actor_hidden()), (std::vector<int32_t>{32, 64}));
}

TEST(ConfigOverride, UnknownPathIsNamed) {
  RunConfig cfg;
  EXPECT_EQ(ApplyOverride(&cfg, "agent.actr_lr=1").message(),
            "unknown config field \"agent.actr_lr\"");
  EXPECT_EQ(ApplyOverride(&cfg, "agnt.actor_lr=1").message(),
            "unknown config field \"agnt.actor_lr\"");
  EXPECT_EQ(ApplyOverride(&cfg, "seed.low=1").message(), "unknown config field \"seed.low\"");
  EXPECT_EQ(ApplyOverride(&cfg, "agent..actor_lr=1").message(),
            "unknown config field \"agent..actor_lr\"");
  EXPECT_TRUE(Contains(ApplyOverride(&cfg, "agent=1").message(), "is a section"));
  EXPECT_TRUE(Contains(ApplyOverride(&cfg, "agent.actor_lr").message(), "not of the form"));
  EXPECT_FALSE(cfg.has_agent());  // Failures change nothing.
}

TEST(ConfigOverride, BadValueIsNamedWithFieldAndType) {
  RunConfig cfg = DefaultConfig(TURN_ROUND);
  const RunConfig before = cfg;
  EXPECT_EQ(ApplyOverride(&cfg, "agent.actor_lr=abc").message(),
            "bad value \"abc\" for agent.actor_lr (double)");
  EXPECT_EQ(ApplyOverride(&cfg, "replay.batch_size=1.5").message(),
            "bad value \"1.5\" for replay.batch_size (int32)");
  EXPECT_EQ(ApplyOverride(&cfg, "replay.batch_size=3000000000").message(),
            "bad value \"3000000000\" for replay.batch_size (int32)");
  EXPECT_EQ(ApplyOverride(&cfg, "seed=-1").message(), "bad value \"-1\" for seed (uint64)");
  EXPECT_EQ(ApplyOverride(&cfg, "replay.prioritized=maybe").message(),
            "bad value \"maybe\" for replay.prioritized (bool)");
  EXPECT_EQ(ApplyOverride(&cfg, "task=landing").message(),
            "bad value \"landing\" for task (enum Task: TURN_ROUND, GUIDANCE, DROP)");
  EXPECT_EQ(ApplyOverride(&cfg, "agent.critic_hidden=64,6x").message(),
            "bad value \"6x\" for agent.critic_hidden (list of int32)");
  EXPECT_EQ(ApplyOverride(&cfg, "agent.actor_lr=").message(),
            "bad value \"\" for agent.actor_lr (double)");
  EXPECT_TRUE(MessageDifferencer::Equals(cfg, before));  // Failures change nothing.
}

// ---------------------------------------------------------------------------
// Validation.

TEST(ConfigValidate, EachOutOfRangeValueIsNamed) {
  struct Case {
    Task task;
    std::string assignment;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {TURN_ROUND, "env.speed_mps=-1", "env.speed_mps must be > 0 (got -1)"},
      {TURN_ROUND, "env.speed_mps=0", "env.speed_mps must be > 0 (got 0)"},
      {GUIDANCE, "env.ny_max_g=0", "env.ny_max_g must be > 0 (got 0)"},
      {TURN_ROUND, "env.win_heading_deg=181", "env.win_heading_deg must be in (0, 180] (got 181)"},
      {GUIDANCE, "env.guidance_min_range_m=60000",
       "env.guidance_min_range_m must be < env.guidance_max_range_m"},
      {TURN_ROUND, "env.turn_round_min_target_m=200000",
       "env.turn_round_min_target_m must be < the airspace"},
      {TURN_ROUND, "env.max_steps=0", "env.max_steps must be >= 1 (got 0)"},
      {TURN_ROUND, "reward.w_heading=-0.5", "reward.w_heading must be in [0, 1000] (got -0.5)"},
      {TURN_ROUND, "reward.mode=reward_mode_unspecified",
       "reward.mode must be paper, pbrs or progress"},
      {TURN_ROUND, "replay.alpha=-0.1", "replay.alpha must be in [0, 1] (got -0.1)"},
      {GUIDANCE, "replay.alpha=1.5", "replay.alpha must be in [0, 1] (got 1.5)"},
      {TURN_ROUND, "replay.samples_per_insert_tolerance=0.5",
       "replay.samples_per_insert_tolerance must be >= max(1, replay.batch_size / "
       "replay.learn_every) = 1 (got 0.5)"},
      {GUIDANCE, "replay.beta0=1.5", "replay.beta0 must be in [0, 1] (got 1.5)"},
      {TURN_ROUND, "replay.batch_size=0", "replay.batch_size must be >= 1 (got 0)"},
      {TURN_ROUND, "replay.batch_size=6000",
       "replay.batch_size must be <= replay.capacity (got 6000 > 5000)"},
      {TURN_ROUND, "replay.max_batch_transitions=5000",
       "replay.max_batch_transitions must be in [1, 4096] (got 5000)"},
      {GUIDANCE, "replay.max_stream_gap=-1",
       "replay.max_stream_gap must be in [0, 1e+12] (got -1)"},
      {TURN_ROUND, "replay.min_size=10",
       "replay.min_size must be in [replay.batch_size, replay.capacity]"},
      {TURN_ROUND, "agent.actor_lr=nan", "agent.actor_lr must be finite (got nan)"},
      {GUIDANCE, "noise.mu=inf", "noise.mu must be finite (got inf)"},
      {TURN_ROUND, "agent.gamma=1.01", "agent.gamma must be in [0, 1] (got 1.01)"},
      {TURN_ROUND, "agent.tau=0", "agent.tau must be in (0, 1] (got 0)"},
      {TURN_ROUND, "agent.adam_beta2=1", "agent.adam_beta2 must be in [0, 1) (got 1)"},
      {TURN_ROUND, "agent.critic_hidden=64,0",
       "agent.critic_hidden[1] must be in [1, 4096] (got 0)"},
      {TURN_ROUND, "agent.policy_delay=0", "agent.policy_delay must be >= 1 (got 0)"},
      {TURN_ROUND, "noise.dt=0", "noise.dt must be > 0 (got 0)"},
      {TURN_ROUND, "noise.kappa=2.5",
       "noise.kappa * noise.dt must be < 2, or the OU update diverges (got 2.5 * 1 = 2.5)"},
      {TURN_ROUND, "agent.adam_eps=1e-50",
       "agent.adam_eps must be 0 or of a magnitude in [1.1754944e-38, 3.4028235e+38], the range "
       "of the learner's floats (got 1e-50)"},
      {GUIDANCE, "agent.actor_hidden=1,1,1,1,1,1,1,1,1,1,1,1,1,1,1",
       "agent.actor_hidden must have at most 14 layers, the bound of the weights message (got "
       "15)"},
      {GUIDANCE, "agent.actor_hidden=1024,1024",
       "agent.actor_hidden gives an actor of 1054721 parameters, more than the 1048576 of the "
       "weights message"},
      {TURN_ROUND, "schedule.envs_per_actor=65537",
       "schedule.envs_per_actor must be in [1, 65536] (got 65537)"},
      {TURN_ROUND, "eval.episodes=0", "eval.episodes must be >= 1 (got 0)"},
      {DROP, "eval.action_repeat=-1", "eval.action_repeat must be in [0, 1000] (got -1)"},
      {TURN_ROUND, "task=task_unspecified",
       "task must be turn_round, guidance or drop (got unspecified)"},
      // spec §6: wind, gusts and the run-in.
      {DROP, "env.wind_min_mps=-1", "env.wind_min_mps must be >= 0 (got -1)"},
      {DROP, "env.wind_min_mps=16", "env.wind_max_mps must be >= env.wind_min_mps (got 15 < 16)"},
      {GUIDANCE, "env.wind_max_mps=200",
       "env.wind_max_mps must be < env.speed_mps, or the wind can stop the UAV over the ground "
       "(got 200 >= 200)"},
      {DROP, "env.wind_max_mps=inf", "env.wind_max_mps must be finite (got inf)"},
      {DROP, "env.wind_gust_kappa=0", "env.wind_gust_kappa must be in (0, 1] (got 0)"},
      {DROP, "env.wind_gust_kappa=1.5", "env.wind_gust_kappa must be in (0, 1] (got 1.5)"},
      {DROP, "env.wind_gust_sigma_mps=-0.5", "env.wind_gust_sigma_mps must be >= 0 (got -0.5)"},
      {DROP, "env.wind_gust_max_mps=-1", "env.wind_gust_max_mps must be >= 0 (got -1)"},
      {DROP, "env.run_in_tolerance_deg=0", "env.run_in_tolerance_deg must be in (0, 180] (got 0)"},
      {DROP, "env.run_in_tolerance_deg=190",
       "env.run_in_tolerance_deg must be in (0, 180] (got 190)"},
      {DROP, "reward.run_in_leg_m=-1", "reward.run_in_leg_m must be in [0, 1e+06] (got -1)"},
      {GUIDANCE, "env.observe_planner=true",
       "env.observe_planner is defined for drop only (the planner flies to a run-in heading), not "
       "guidance"},
      {DROP, "reward.mode=paper",
       "reward.mode=paper is not defined for drop, whose run-in heading the paper's shaping does "
       "not know: use reward.mode=pbrs"},
  };
  for (const Case& c : cases) {
    const std::string message = ValidationError(c.task, {c.assignment});
    EXPECT_TRUE(Contains(message, c.expected)) << c.assignment;
    EXPECT_EQ(message.find("; "), std::string::npos)
        << c.assignment << " gave more than one problem: " << message;
  }
}

TEST(ConfigValidate, ReportsEveryProblem) {
  const std::string message = ValidationError(
      TURN_ROUND,
      {"env.speed_mps=-1", "replay.batch_size=0", "agent.gamma=2", "agent.critic_lr=nan"});
  EXPECT_TRUE(Contains(message, "env.speed_mps must be > 0 (got -1)"));
  EXPECT_TRUE(Contains(message, "replay.batch_size must be >= 1 (got 0)"));
  EXPECT_TRUE(Contains(message, "agent.gamma must be in [0, 1] (got 2)"));
  EXPECT_TRUE(Contains(message, "agent.critic_lr must be finite (got nan)"));
  EXPECT_TRUE(Contains(message, "; "));
}

// spec §3: reward.mode=paper uses each task's own factors (turn round h and m,
// guidance q and m); a weight the task's paper shaping lacks must be 0.
TEST(ConfigValidate, PaperModeDefaultsUseEachTasksOwnFactors) {
  const StatusOr<RunConfig> guidance = BuildConfig("", GUIDANCE, {"reward.mode=paper"});
  ASSERT_TRUE(guidance.ok()) << guidance.status().message();
  EXPECT_EQ(guidance->reward().w_heading(), 0.0);  // Eq. 16 has no heading factor
  EXPECT_EQ(guidance->reward().w_distance(), 0.5);
  EXPECT_EQ(guidance->reward().w_manoeuvre(), 0.5);
  const StatusOr<RunConfig> turn_round = BuildConfig("", TURN_ROUND, {"reward.mode=paper"});
  ASSERT_TRUE(turn_round.ok()) << turn_round.status().message();
  EXPECT_EQ(turn_round->reward().w_heading(), 0.25);
  EXPECT_EQ(turn_round->reward().w_distance(), 0.0);  // Eq. 15 has no distance factor
  EXPECT_EQ(turn_round->reward().w_manoeuvre(), 0.25);
  // pbrs keeps all three in Phi.
  EXPECT_EQ(DefaultConfig(GUIDANCE).reward().w_heading(), 0.5);
}

TEST(ConfigValidate, PaperModeRejectsAWeightTheTaskDoesNotUse) {
  const StatusOr<RunConfig> guidance =
      BuildConfig("", GUIDANCE, {"reward.mode=paper", "reward.w_heading=0.5"});
  ASSERT_FALSE(guidance.ok());
  EXPECT_EQ(guidance.status().message(),
            "reward.w_heading must be 0 for guidance with reward.mode=paper, whose shaping is "
            "F = w_d q + w_m m (spec §3, Eq. 16) (got 0.5)");
  const StatusOr<RunConfig> turn_round =
      BuildConfig("", TURN_ROUND, {"reward.mode=paper", "reward.w_distance=0.1"});
  ASSERT_FALSE(turn_round.ok());
  EXPECT_EQ(turn_round.status().message(),
            "reward.w_distance must be 0 for turn_round with reward.mode=paper, whose shaping is "
            "F = w_h h + w_m m (spec §3, Eq. 15) (got 0.1)");
  // A resolved pbrs config switched to paper keeps its pinned weights: named too.
  EXPECT_TRUE(Contains(ValidationError(GUIDANCE, {"reward.mode=paper"}), "reward.w_heading"));
  // pbrs may use every weight.
  EXPECT_TRUE(BuildConfig("", TURN_ROUND, {"reward.w_distance=0.1"}).ok());
}

// Gusts count into the strongest wind only when they are on.
TEST(ConfigValidate, StrongestWindWithGustsStaysBelowTheAirspeed) {
  EXPECT_TRUE(BuildConfig("", DROP, {"env.wind_gust_max_mps=150"}).ok());  // gusts off
  const StatusOr<RunConfig> gusty =
      BuildConfig("", DROP, {"env.wind_gusts=true", "env.wind_gust_max_mps=150"});
  ASSERT_FALSE(gusty.ok());
  EXPECT_TRUE(Contains(gusty.status().message(),
                       "env.wind_max_mps + sqrt(2) * env.wind_gust_max_mps must be < "
                       "env.speed_mps, or the wind can stop the UAV over the ground (got 15 + "
                       "sqrt(2) * 150 = "));
  EXPECT_TRUE(BuildConfig("", DROP, {"env.wind_gusts=true"}).ok());
  // Wind for guidance (a robustness test of a guidance policy).
  const StatusOr<RunConfig> windy = BuildConfig("", GUIDANCE, {"env.wind_max_mps=12"});
  ASSERT_TRUE(windy.ok()) << windy.status().message();
  EXPECT_EQ(windy->env().wind_max_mps(), 12.0);
  EXPECT_EQ(windy->env().wind_min_mps(), 0.0);
  EXPECT_EQ(ObservationDim(GUIDANCE, false), 3);  // its observation has no wind
}

TEST(ConfigValidate, BoundaryValuesAreAccepted) {
  const std::vector<std::string> boundaries = {"replay.alpha=0",
                                               "replay.alpha=1",
                                               "replay.beta0=1",
                                               "replay.min_size=5000",
                                               "replay.batch_size=4096",
                                               "replay.samples_per_insert_tolerance=1",
                                               "agent.tau=1",
                                               "agent.gamma=1",
                                               "agent.policy_delay=1",
                                               "noise.kappa=1.99",
                                               "agent.actor_hidden=1,1,1,1,1,1,1,1,1,1,1,1,1,1"};
  for (const std::string& assignment : boundaries) {
    const StatusOr<RunConfig> cfg = BuildConfig("", TURN_ROUND, {assignment});
    EXPECT_TRUE(cfg.ok()) << assignment << ": " << cfg.status().message();
  }
  for (const char* assignment :
       {"env.wind_min_mps=15", "env.wind_max_mps=199.9", "env.wind_gust_kappa=1",
        "env.wind_gust_sigma_mps=0", "env.wind_gust_max_mps=0", "env.run_in_tolerance_deg=180",
        "reward.run_in_leg_m=0"}) {
    const StatusOr<RunConfig> cfg = BuildConfig("", DROP, {assignment});
    EXPECT_TRUE(cfg.ok()) << assignment << ": " << cfg.status().message();
  }
}

// ---------------------------------------------------------------------------
// Printing and building.

TEST(ConfigText, RoundTripsThroughLoadConfigFile) {
  for (const Task task : {TURN_ROUND, GUIDANCE, DROP}) {
    RunConfig cfg = DefaultConfig(task);
    cfg.mutable_agent()->set_actor_lr(0.1);  // Not exactly representable.
    cfg.mutable_noise()->set_mu(-1e-300);
    cfg.set_seed(18446744073709551615u);
    const StatusOr<RunConfig> loaded = LoadConfigFile(WriteTempFile(ToText(cfg)));
    ASSERT_TRUE(loaded.ok()) << loaded.status().message();
    std::string differences;
    MessageDifferencer differencer;
    differencer.ReportDifferencesToString(&differences);
    EXPECT_TRUE(differencer.Compare(cfg, loaded.value())) << differences;
  }
}

TEST(ConfigText, JsonHasEveryFieldAndParsesBack) {
  const RunConfig cfg = DefaultConfig(GUIDANCE);
  const std::string json = ToJson(cfg);
  EXPECT_TRUE(Contains(json, "\"task\":\"GUIDANCE\""));
  EXPECT_TRUE(Contains(json, "\"actor_lr\":"));
  EXPECT_TRUE(Contains(json, "\"w_heading\":0"));
  RunConfig parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok());
  EXPECT_TRUE(MessageDifferencer::Equals(cfg, parsed));
}

TEST(ConfigBuild, OverridesWinOverTheFile) {
  const std::string path =
      WriteTempFile("task: GUIDANCE\nagent { actor_lr: 1e-3 critic_lr: 2e-3 }\n");
  const StatusOr<RunConfig> cfg =
      BuildConfig(path, TASK_UNSPECIFIED, {"agent.actor_lr=5e-4", "agent.actor_lr=6e-4"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->agent().actor_lr(), 6e-4);   // Last override wins.
  EXPECT_EQ(cfg->agent().critic_lr(), 2e-3);  // From the file.
  EXPECT_EQ(cfg->replay().batch_size(), 64);  // Guidance default.
  EXPECT_EQ(cfg->env().speed_mps(), 200.0);   // Schema default.
}

TEST(ConfigBuild, TaskOverrideSelectsTaskDefaults) {
  const std::string path = WriteTempFile("task: GUIDANCE\n");
  const StatusOr<RunConfig> turn = BuildConfig(path, TURN_ROUND, {});
  ASSERT_TRUE(turn.ok()) << turn.status().message();
  EXPECT_EQ(turn->task(), TURN_ROUND);
  EXPECT_EQ(turn->replay().capacity(), 5000);
  // An explicit task= override comes after the task override and wins.
  const StatusOr<RunConfig> guidance = BuildConfig("", TURN_ROUND, {"task=guidance"});
  ASSERT_TRUE(guidance.ok()) << guidance.status().message();
  EXPECT_EQ(guidance->replay().capacity(), 10000);
  EXPECT_TRUE(MessageDifferencer::Equals(guidance.value(), DefaultConfig(GUIDANCE)));
  const StatusOr<RunConfig> drop = BuildConfig("", TURN_ROUND, {"task=DROP"});
  ASSERT_TRUE(drop.ok()) << drop.status().message();
  EXPECT_TRUE(MessageDifferencer::Equals(drop.value(), DefaultConfig(DROP)));
}

TEST(ConfigBuild, ReportsFileOverrideAndValidationErrors) {
  const StatusOr<RunConfig> missing =
      BuildConfig(::testing::TempDir() + "airdrop_no_such_config.txt", TURN_ROUND, {});
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(Contains(missing.status().message(), "airdrop_no_such_config.txt"));

  const StatusOr<RunConfig> bad_overrides =
      BuildConfig("", TURN_ROUND, {"agent.actr_lr=1", "seed=x"});
  ASSERT_FALSE(bad_overrides.ok());
  EXPECT_TRUE(Contains(bad_overrides.status().message(), "unknown config field \"agent.actr_lr\""));
  EXPECT_TRUE(Contains(bad_overrides.status().message(), "bad value \"x\" for seed (uint64)"));

  const StatusOr<RunConfig> invalid = BuildConfig("", GUIDANCE, {"replay.capacity=16"});
  ASSERT_FALSE(invalid.ok());
  EXPECT_TRUE(Contains(invalid.status().message(),
                       "replay.batch_size must be <= replay.capacity (got 64 > 16)"));
}

TEST(ConfigNames, TaskAndRewardModeNamesRoundTrip) {
  for (const Task task : {TURN_ROUND, GUIDANCE, DROP}) {
    const StatusOr<Task> parsed = ParseTask(TaskName(task));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(parsed.value(), task);
  }
  EXPECT_EQ(TaskName(TURN_ROUND), "turn_round");
  EXPECT_EQ(TaskName(GUIDANCE), "guidance");
  EXPECT_EQ(TaskName(DROP), "drop");
  EXPECT_TRUE(ParseTask("Drop").ok());
  EXPECT_EQ(TaskName(TASK_UNSPECIFIED), "unspecified");
  EXPECT_TRUE(ParseTask("TURN_ROUND").ok());
  EXPECT_FALSE(ParseTask("task_unspecified").ok());
  EXPECT_EQ(ParseTask("landing").status().message(),
            "unknown task \"landing\" (expected turn_round, guidance or drop)");

  EXPECT_EQ(RewardModeName(PAPER), "paper");
  EXPECT_EQ(RewardModeName(PBRS), "pbrs");
  StatusOr<RewardMode> mode = ParseRewardMode("PBRS");
  ASSERT_TRUE(mode.ok());
  EXPECT_EQ(*mode, PBRS);
  EXPECT_FALSE(ParseRewardMode("shaped").ok());
  EXPECT_EQ(ParseRewardMode("shaped").status().message(),
            "unknown reward mode \"shaped\" (expected paper, pbrs or progress)");
}

}  // namespace
}  // namespace airdrop::config
