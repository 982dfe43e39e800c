#include "common/config/config_reflect.h"

#include <cstdio>
#include <cstdlib>

#include "common/base/strings.h"

namespace airdrop::config::reflect {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;

std::string FieldPath(std::string_view prefix, const FD* field) {
  return prefix.empty() ? field->name() : std::string(prefix) + "." + field->name();
}

std::vector<std::string> EnumValueNames(const pb::EnumDescriptor* type) {
  std::vector<std::string> names;
  for (int i = 0; i < type->value_count(); ++i) {
    if (type->value(i)->number() != 0) {
      names.push_back(type->value(i)->name());
    }
  }
  return names;
}

std::string TypeDescription(const FD* field) {
  const std::string list = field->is_repeated() ? "list of " : "";
  if (field->cpp_type() != FD::CPPTYPE_ENUM) {
    return list + field->type_name();
  }
  return list + "enum " + field->enum_type()->name() + ": " +
         strings::Join(EnumValueNames(field->enum_type()), ", ");
}

void FillSchemaDefaults(pb::Message* message) {
  const pb::Descriptor* type = message->GetDescriptor();
  const pb::Reflection* reflection = message->GetReflection();
  for (int i = 0; i < type->field_count(); ++i) {
    const FD* field = type->field(i);
    if (field->is_repeated()) {
      continue;  // No schema default; empty is the default.
    }
    if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
      FillSchemaDefaults(reflection->MutableMessage(message, field));
      continue;
    }
    if (reflection->HasField(*message, field)) {
      continue;
    }
    if (!field->has_default_value()) {
      // A schema change without a matching task default (config_defaults.cc).
      std::fprintf(stderr, "config: %s has neither a schema default nor a task default\n",
                   field->full_name().c_str());
      std::abort();
    }
    switch (field->cpp_type()) {
      case FD::CPPTYPE_INT32:
        reflection->SetInt32(message, field, field->default_value_int32());
        break;
      case FD::CPPTYPE_INT64:
        reflection->SetInt64(message, field, field->default_value_int64());
        break;
      case FD::CPPTYPE_UINT32:
        reflection->SetUInt32(message, field, field->default_value_uint32());
        break;
      case FD::CPPTYPE_UINT64:
        reflection->SetUInt64(message, field, field->default_value_uint64());
        break;
      case FD::CPPTYPE_DOUBLE:
        reflection->SetDouble(message, field, field->default_value_double());
        break;
      case FD::CPPTYPE_FLOAT:
        reflection->SetFloat(message, field, field->default_value_float());
        break;
      case FD::CPPTYPE_BOOL:
        reflection->SetBool(message, field, field->default_value_bool());
        break;
      case FD::CPPTYPE_ENUM:
        reflection->SetEnum(message, field, field->default_value_enum());
        break;
      case FD::CPPTYPE_STRING:
        reflection->SetString(message, field, field->default_value_string());
        break;
      case FD::CPPTYPE_MESSAGE:
        break;  // Handled above.
    }
  }
}

void ForEachFloatingValue(const pb::Message& message, std::string_view prefix,
                          const std::function<void(const std::string&, double)>& visit) {
  const pb::Descriptor* type = message.GetDescriptor();
  const pb::Reflection* r = message.GetReflection();
  for (int i = 0; i < type->field_count(); ++i) {
    const FD* field = type->field(i);
    const std::string path = FieldPath(prefix, field);
    const int count = field->is_repeated() ? r->FieldSize(message, field) : 1;
    for (int j = 0; j < count; ++j) {
      const std::string name = field->is_repeated() ? path + "[" + std::to_string(j) + "]" : path;
      switch (field->cpp_type()) {
        case FD::CPPTYPE_MESSAGE:
          ForEachFloatingValue(field->is_repeated() ? r->GetRepeatedMessage(message, field, j)
                                                    : r->GetMessage(message, field),
                               name, visit);
          break;
        case FD::CPPTYPE_DOUBLE:
          visit(name, field->is_repeated() ? r->GetRepeatedDouble(message, field, j)
                                           : r->GetDouble(message, field));
          break;
        case FD::CPPTYPE_FLOAT:
          visit(name, field->is_repeated() ? r->GetRepeatedFloat(message, field, j)
                                           : r->GetFloat(message, field));
          break;
        default:
          break;
      }
    }
  }
}

std::string EnumValueName(const pb::EnumDescriptor* type, int number,
                          std::string_view unspecified) {
  if (number == 0) {
    return std::string(unspecified);
  }
  const pb::EnumValueDescriptor* value = type->FindValueByNumber(number);
  return value == nullptr ? std::string(unspecified) : strings::ToLower(value->name());
}

StatusOr<int> ParseEnumValueName(const pb::EnumDescriptor* type, std::string_view name,
                                 std::string_view what) {
  std::vector<std::string> expected;
  for (int i = 0; i < type->value_count(); ++i) {
    const pb::EnumValueDescriptor* value = type->value(i);
    if (value->number() == 0) {
      continue;
    }
    if (strings::EqualsIgnoreCase(value->name(), name)) {
      return value->number();
    }
    expected.push_back(strings::ToLower(value->name()));
  }
  // "a or b", "a, b or c".
  std::string list = expected.empty() ? "" : expected.back();
  if (expected.size() > 1) {
    expected.pop_back();
    list = strings::Join(expected, ", ") + " or " + list;
  }
  return Status::Error("unknown " + std::string(what) + " " + strings::Quote(name) + " (expected " +
                       list + ")");
}

}  // namespace airdrop::config::reflect
