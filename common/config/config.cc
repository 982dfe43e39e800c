// BuildConfig() and the task / reward-mode names (common/config/config.h). The other
// jobs of the configuration have a file each:
//   config_defaults.cc   task defaults, ResolveDefaults(), DefaultConfig()
//   config_file.cc       LoadConfigFile(), ToText(), ToJson()
//   config_overrides.cc  ApplyOverride()
//   config_validate.cc   one validator per section, Validate()
//   config_reflect.*     protobuf reflection shared by the above
//   config_strings.*     string helpers
#include "common/config/config.h"

#include <utility>

#include "common/base/strings.h"
#include "common/config/config_reflect.h"

namespace airdrop::config {

StatusOr<RunConfig> BuildConfig(const std::string& file_or_empty, Task task_override_or_unspecified,
                                const std::vector<std::string>& overrides) {
  RunConfig cfg;
  if (!file_or_empty.empty()) {
    StatusOr<RunConfig> loaded = LoadConfigFile(file_or_empty);
    if (!loaded.ok()) {
      return loaded.status();
    }
    cfg = std::move(loaded).value();
  }
  if (task_override_or_unspecified != TASK_UNSPECIFIED) {
    cfg.set_task(task_override_or_unspecified);
  }

  std::vector<std::string> errors;
  for (const std::string& assignment : overrides) {
    const Status status = ApplyOverride(&cfg, assignment);
    if (!status.ok()) {
      errors.push_back(status.message());
    }
  }
  if (!errors.empty()) {
    return Status::Error(strings::Join(errors, "; "));
  }

  ResolveDefaults(&cfg);
  const Status valid = Validate(cfg);
  if (!valid.ok()) {
    return valid;
  }
  return cfg;
}

std::string TaskName(Task task) {
  return reflect::EnumValueName(Task_descriptor(), task, "unspecified");
}

StatusOr<Task> ParseTask(std::string_view name) {
  StatusOr<int> number = reflect::ParseEnumValueName(Task_descriptor(), name, "task");
  if (!number.ok()) {
    return number.status();
  }
  return static_cast<Task>(*number);
}

std::string RewardModeName(RewardMode mode) {
  return reflect::EnumValueName(RewardMode_descriptor(), mode, "unspecified");
}

StatusOr<RewardMode> ParseRewardMode(std::string_view name) {
  StatusOr<int> number = reflect::ParseEnumValueName(RewardMode_descriptor(), name, "reward mode");
  if (!number.ok()) {
    return number.status();
  }
  return static_cast<RewardMode>(*number);
}

}  // namespace airdrop::config
