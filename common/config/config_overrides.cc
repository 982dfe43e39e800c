// Command-line overrides, "section.field=value" (ApplyOverride in
// common/config/config.h): the path is resolved on the schema, the value parsed for
// the field's type, and only then is the message changed.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "common/base/parse.h"
#include "common/base/strings.h"
#include "common/config/config.h"
#include "common/config/config_reflect.h"

namespace airdrop::config {
namespace {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;
using strings::Quote;
using strings::Split;
using strings::Trim;

struct EnumNumber {
  int number;
};
using Scalar = std::variant<int32_t, int64_t, uint32_t, uint64_t, double, float, bool, EnumNumber,
                            std::string>;

// Parses one element for `field`; nullopt if it does not parse for its type.
std::optional<Scalar> ParseScalar(const FD* field, std::string_view raw) {
  if (field->cpp_type() == FD::CPPTYPE_STRING) {
    return Scalar(std::string(raw));
  }
  const std::string_view text = Trim(raw);
  auto wrap = [](auto parsed) -> std::optional<Scalar> {
    if (!parsed) {
      return std::nullopt;
    }
    return Scalar(*parsed);
  };
  switch (field->cpp_type()) {
    case FD::CPPTYPE_INT32:
      return wrap(ParseNumber<int32_t>(text));
    case FD::CPPTYPE_INT64:
      return wrap(ParseNumber<int64_t>(text));
    case FD::CPPTYPE_UINT32:
      return wrap(ParseNumber<uint32_t>(text));
    case FD::CPPTYPE_UINT64:
      return wrap(ParseNumber<uint64_t>(text));
    case FD::CPPTYPE_DOUBLE:
      return wrap(ParseNumber<double>(text));
    case FD::CPPTYPE_FLOAT:
      return wrap(ParseNumber<float>(text));
    case FD::CPPTYPE_BOOL:
      if (strings::EqualsIgnoreCase(text, "true") || text == "1") {
        return Scalar(true);
      }
      if (strings::EqualsIgnoreCase(text, "false") || text == "0") {
        return Scalar(false);
      }
      return std::nullopt;
    case FD::CPPTYPE_ENUM: {
      const pb::EnumDescriptor* type = field->enum_type();
      for (int i = 0; i < type->value_count(); ++i) {
        if (strings::EqualsIgnoreCase(type->value(i)->name(), text)) {
          return Scalar(EnumNumber{type->value(i)->number()});
        }
      }
      return std::nullopt;
    }
    case FD::CPPTYPE_STRING:
    case FD::CPPTYPE_MESSAGE:
      break;
  }
  return std::nullopt;
}

// `bad value "abc" for agent.actor_lr (double)`.
Status BadValue(std::string_view value, const std::string& path, const FD* field) {
  return Status::Error("bad value " + Quote(value) + " for " + path + " (" +
                       reflect::TypeDescription(field) + ")");
}

// Sets (singular) or appends (repeated) `value`, which ParseScalar made for `field`.
void StoreScalar(pb::Message* message, const FD* field, const Scalar& value) {
  const pb::Reflection* r = message->GetReflection();
  const bool add = field->is_repeated();
  switch (field->cpp_type()) {
    case FD::CPPTYPE_INT32:
      add ? r->AddInt32(message, field, std::get<int32_t>(value))
          : r->SetInt32(message, field, std::get<int32_t>(value));
      break;
    case FD::CPPTYPE_INT64:
      add ? r->AddInt64(message, field, std::get<int64_t>(value))
          : r->SetInt64(message, field, std::get<int64_t>(value));
      break;
    case FD::CPPTYPE_UINT32:
      add ? r->AddUInt32(message, field, std::get<uint32_t>(value))
          : r->SetUInt32(message, field, std::get<uint32_t>(value));
      break;
    case FD::CPPTYPE_UINT64:
      add ? r->AddUInt64(message, field, std::get<uint64_t>(value))
          : r->SetUInt64(message, field, std::get<uint64_t>(value));
      break;
    case FD::CPPTYPE_DOUBLE:
      add ? r->AddDouble(message, field, std::get<double>(value))
          : r->SetDouble(message, field, std::get<double>(value));
      break;
    case FD::CPPTYPE_FLOAT:
      add ? r->AddFloat(message, field, std::get<float>(value))
          : r->SetFloat(message, field, std::get<float>(value));
      break;
    case FD::CPPTYPE_BOOL:
      add ? r->AddBool(message, field, std::get<bool>(value))
          : r->SetBool(message, field, std::get<bool>(value));
      break;
    case FD::CPPTYPE_ENUM:
      add ? r->AddEnumValue(message, field, std::get<EnumNumber>(value).number)
          : r->SetEnumValue(message, field, std::get<EnumNumber>(value).number);
      break;
    case FD::CPPTYPE_STRING:
      add ? r->AddString(message, field, std::get<std::string>(value))
          : r->SetString(message, field, std::get<std::string>(value));
      break;
    case FD::CPPTYPE_MESSAGE:
      AIRDROP_CHECK(false && "sections are rejected before StoreScalar");
      break;
  }
}

}  // namespace

Status ApplyOverride(RunConfig* cfg, const std::string& assignment) {
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos) {
    return Status::Error("override " + Quote(assignment) +
                         " is not of the form section.field=value");
  }
  const std::string path(Trim(std::string_view(assignment).substr(0, equals)));
  const std::string_view value = std::string_view(assignment).substr(equals + 1);

  // Resolve the whole path on descriptors first, so a failure changes nothing.
  std::vector<const FD*> chain;
  const FD* leaf = nullptr;
  const pb::Descriptor* type = RunConfig::descriptor();
  for (const std::string_view part : Split(path, '.')) {
    const FD* field = type == nullptr ? nullptr : type->FindFieldByName(std::string(part));
    if (field == nullptr) {
      return Status::Error("unknown config field " + Quote(path));
    }
    chain.push_back(field);
    leaf = field;
    const bool is_section = field->cpp_type() == FD::CPPTYPE_MESSAGE && !field->is_repeated();
    type = is_section ? field->message_type() : nullptr;
  }
  if (leaf == nullptr) {  // Not reached: Split() yields at least one part.
    return Status::Error("unknown config field " + Quote(path));
  }
  if (leaf->cpp_type() == FD::CPPTYPE_MESSAGE) {
    return Status::Error("config field " + Quote(path) + " is a section; override its fields as " +
                         path + ".<field>=value");
  }

  std::vector<Scalar> parsed;
  const std::string_view list = leaf->is_repeated() ? Trim(value) : value;
  const std::vector<std::string_view> elements =
      leaf->is_repeated() ? (list.empty() ? std::vector<std::string_view>{} : Split(list, ','))
                          : std::vector<std::string_view>{value};
  for (const std::string_view element : elements) {
    std::optional<Scalar> scalar = ParseScalar(leaf, element);
    if (!scalar) {
      return BadValue(element, path, leaf);
    }
    parsed.push_back(std::move(*scalar));
  }

  pb::Message* message = cfg;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    message = message->GetReflection()->MutableMessage(message, chain[i]);
  }
  if (leaf->is_repeated()) {
    message->GetReflection()->ClearField(message, leaf);
  }
  for (const Scalar& scalar : parsed) {
    StoreScalar(message, leaf, scalar);
  }
  return Status::Ok();
}

}  // namespace airdrop::config
