// Run configuration: how every airdrop process (actor, replay, learner,
// evaluator) turns a text-format file, an optional task and command-line
// overrides into one complete, checked RunConfig (schema and spec defaults in
// common/proto/config.proto).
//
// A process calls BuildConfig() once at start-up. After it every field is set
// explicitly, so ToText() / ToJson() echo the whole configuration into logs
// and reports, and a printed configuration reloads to the same run.
//
// Defaults come in two kinds:
//   - schema defaults ([default = ...] in config.proto), the same for every task;
//   - task defaults (episode length, wind, schedule, replay sizes, networks, reward),
//     kept in one table in config_defaults.cc and applied by ResolveDefaults().
// Only UNSET fields are filled, so anything given in the file or an override
// wins. Resolving pins every field: changing the task of an already resolved
// config does not re-derive the task defaults.
//
// Errors are values (Status / StatusOr) with messages that name the file,
// line:column and the field. Free functions without shared state: safe to call
// concurrently on distinct RunConfig objects.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"
#include "common/proto/config.pb.h"

namespace airdrop::config {

// A RunConfig for `task` with every field set to its default (schema and task
// defaults). DefaultConfig(TASK_UNSPECIFIED) gets the turn-round task defaults
// but keeps task unspecified, so it fails Validate().
RunConfig DefaultConfig(Task task);

// Fills every unset field of `cfg`, recursively, creating sub-messages:
// first the task defaults for cfg->task() (the task's Task::ApplyDefaults,
// common/sim/task.h; turn round if task is unset, which is the schema
// default; also turn round if task is TASK_UNSPECIFIED, which Validate()
// then rejects), with 0 for a reward weight the task's paper shaping does
// not use when reward.mode is paper (spec §3), then
// replay.min_size = replay.batch_size and
// replay.samples_per_insert_tolerance = 16 * replay.batch_size, then every
// remaining field with its schema default. A repeated field counts as unset
// when empty. Set fields are never changed. Aborts (a bug, not bad input) if
// a field has neither a schema default nor a task default.
void ResolveDefaults(RunConfig* cfg);

// Reads a text-format RunConfig (TextFormat syntax, `#` comments) from `path`.
// Unset fields stay unset (run ResolveDefaults() or use BuildConfig()).
// Fails if the file cannot be read, or on any syntax error, unknown field,
// bad value, bad enum name, field set twice or unclosed section. Every
// problem reads "<path>:<line>:<column>: <what>", with 1-based line and byte
// column, all of them joined by "; ", e.g.
//   config.txt:3:3: unknown field "agent.actr_lr"
//   config.txt:2:9: bad value "FOO" for reward.mode (enum RewardMode: PAPER, PBRS, PROGRESS)
//   config.txt:2:1: seed is set twice (first on line 1)
//   config.txt:3:1: end of file inside section "agent" (opened at config.txt:1:7): missing "}"
// Other syntax errors carry protobuf's text-format parser's own words after
// "text format: ". Enum names in a file are exact (TextFormat rules); only
// command-line overrides are case-insensitive.
StatusOr<RunConfig> LoadConfigFile(const std::string& path);

// Applies one command-line override "section.field=value" (or "field=value"
// for top-level fields such as seed or task) to `cfg`:
//   numbers      agent.actor_lr=3e-4, seed=7 (decimal; range-checked for the
//                field's type; doubles also accept inf / nan, which Validate()
//                then rejects)
//   bools        replay.prioritized=false (true / false / 1 / 0, any case)
//   enums        task=guidance, reward.mode=PBRS (value names, any case)
//   repeated     agent.critic_hidden=64,64 (comma-separated; replaces the whole
//                field; an empty value clears it, so the default applies again)
//   strings      taken verbatim (everything after the first '=').
// Spaces around the path and around numeric / bool / enum values are ignored.
// Fails, leaving `cfg` unchanged, on a malformed assignment, an unknown path
// (`unknown config field "agent.actr_lr"`), a path naming a whole section, or a
// value that does not parse (`bad value "abc" for agent.actor_lr (double)`).
Status ApplyOverride(RunConfig* cfg, const std::string& assignment);

// Range checks on a resolved config (after ResolveDefaults()): the task set,
// then each section's validator of common/config/config_validate.h, the single
// source of the limits (physical quantities positive, probabilities and
// rates in their intervals, sizes consistent, enums set, every double
// finite), then the task's own checks (Task::Validate, common/sim/task.h:
// its reward modes, paper-mode weights, drop's settings elsewhere). Returns
// all problems in one message joined by "; ", each naming the field and
// value, e.g.
//   env.speed_mps must be > 0 (got -1); agent.actor_lr must be finite (got nan)
Status Validate(const RunConfig& cfg);

// The one entry point for processes: loads `file_or_empty` (an empty string
// means start from an empty RunConfig), sets the task to
// `task_override_or_unspecified` unless it is TASK_UNSPECIFIED, applies
// `overrides` in order (a later one wins, and "task=..." there beats the task
// override), then ResolveDefaults() and Validate(). Fails with the first file
// error, all override errors, or all validation problems.
StatusOr<RunConfig> BuildConfig(const std::string& file_or_empty, Task task_override_or_unspecified,
                                const std::vector<std::string>& overrides);

// Text format, one field per line; LoadConfigFile() reads it back to an equal
// message. After resolution every field is printed.
std::string ToText(const RunConfig& cfg);

// One-line JSON with the proto field names and every field printed, for
// reports. Enums are printed by name and 64-bit integers as JSON strings
// (proto3 JSON mapping).
std::string ToJson(const RunConfig& cfg);

// "turn_round" / "guidance" / "drop"; "unspecified" for TASK_UNSPECIFIED
// (and for a number outside the enum).
std::string TaskName(Task task);
// Accepts "turn_round" / "guidance" / "drop" in any case; fails on anything
// else, including "task_unspecified", naming the accepted ones.
StatusOr<Task> ParseTask(std::string_view name);

// "paper" / "pbrs"; "unspecified" for REWARD_MODE_UNSPECIFIED.
std::string RewardModeName(RewardMode mode);
// Accepts "paper" / "pbrs" in any case; fails on anything else.
StatusOr<RewardMode> ParseRewardMode(std::string_view name);

}  // namespace airdrop::config
