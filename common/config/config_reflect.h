// Protobuf reflection over configuration messages, shared by the parts of
// common/config (defaults, overrides, file loading, validation): dotted
// field paths, readable type names, schema defaults, a walk over every
// floating-point value, and enum names.
//
// Works on any message, not only RunConfig. Free functions without shared
// state: safe to call concurrently on distinct messages.
#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"

namespace airdrop::config::reflect {

// "agent.actor_lr" for field actor_lr under prefix "agent"; the field's name
// alone under an empty prefix.
std::string FieldPath(std::string_view prefix, const google::protobuf::FieldDescriptor* field);

// The names of an enum's values in declaration order, without value 0 (the
// UNSPECIFIED placeholder, which no configuration may choose).
std::vector<std::string> EnumValueNames(const google::protobuf::EnumDescriptor* type);

// "double", "int32", ..., "enum RewardMode: PAPER, PBRS", prefixed with
// "list of " for a repeated field.
std::string TypeDescription(const google::protobuf::FieldDescriptor* field);

// Sets every unset singular field below `message`, recursively (creating
// sub-messages), to its [default = ...]. Repeated fields are left as they
// are. Aborts (a schema bug, not bad input) on a field without a default.
void FillSchemaDefaults(google::protobuf::Message* message);

// Calls visit(path, value) for every double and float in `message`,
// recursively, repeated elements as "path[i]".
void ForEachFloatingValue(const google::protobuf::Message& message, std::string_view prefix,
                          const std::function<void(const std::string&, double)>& visit);

// Lower-case name of enum value `number` ("pbrs"), or `unspecified` for 0 or
// a number the enum does not have.
std::string EnumValueName(const google::protobuf::EnumDescriptor* type, int number,
                          std::string_view unspecified);

// The number of the value named `name` in any case, value 0 excluded; fails
// with `unknown <what> "<name>" (expected a or b)`.
StatusOr<int> ParseEnumValueName(const google::protobuf::EnumDescriptor* type,
                                 std::string_view name, std::string_view what);

}  // namespace airdrop::config::reflect
