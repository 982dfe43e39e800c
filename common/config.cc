#include "common/config.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>
#include <variant>

namespace airdrop::config {
namespace {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;

struct TaskDefaults {
  int32_t max_steps;
  int32_t episodes;
  int32_t learn_every;
  int32_t batch_size;
  int32_t capacity;
  std::vector<int32_t> actor_hidden;
  std::vector<int32_t> critic_hidden;
  RewardMode reward_mode;
  double w_heading;
  double w_distance;
  double w_manoeuvre;
  int32_t validate_every;
  bool twin_critics;
};

// ===========================================================================
// Task-dependent defaults: the ONE place to change them. These are the fields
// that config.proto leaves without a [default]. TASK_UNSPECIFIED gets the
// turn-round column (Validate() rejects it anyway).
//
// Derived for both tasks, in ResolveDefaults():
//   replay.min_size = replay.batch_size,
//   replay.samples_per_insert_tolerance = 16 * replay.batch_size (Step 6: with
//   2 batches of lead the cluster's processes took turns waiting on each
//   other; 16 lets the learner ask for several minibatches per message and
//   the actors run a few episodes' steps ahead, and the ratio over the run
//   stays exact).
//
// The reward rows follow SPEC 3: the mode and weights with the best
// Monte-Carlo win rate. For turn round, Phi = 0.25 h + 0.25 m beat SPEC's
// probe's 0.5 h + 0.5 m over 40 in-process seeds (98.5 % against 95.6 %
// mean, no seed below 95 % against 4; deploy/seed_sweep.sh, README).
// ===========================================================================
TaskDefaults TaskDefaultsFor(Task task) {
  const auto pick = [task](auto turn_round, auto guidance) {
    return task == GUIDANCE ? guidance : turn_round;
  };
  using Sizes = std::vector<int32_t>;
  // clang-format off
  return {
      //                    turn round      guidance                source
      .max_steps     = pick(300,            1000),                  // SPEC 2: loss after T steps
      .episodes      = pick(1000,           6000),                  // M, SPEC 4 / Tables 2, 6
      .learn_every   = pick(32,             64),                    // K, SPEC 4 / Tables 2, 6
      .batch_size    = pick(32,             64),                    // k, SPEC 4 / Tables 2, 6
      .capacity      = pick(5000,           10000),                 // D, SPEC 4 / Tables 2, 6
      .actor_hidden  = pick(Sizes{32, 64},  Sizes{32, 64, 64}),     // SPEC 4 / Tables 4, 8
      .critic_hidden = pick(Sizes{32, 64},  Sizes{32, 64, 64, 64}), // SPEC 4 / Tables 3, 7
      .reward_mode   = pick(PBRS,           PBRS),                  // SPEC 3: chosen by MC win rate (README)
      .w_heading     = pick(0.25,           0.5),                   // w_h, SPEC 3; README
      .w_distance    = pick(0.0,            0.5),                   // w_d, SPEC 3 
      .w_manoeuvre   = pick(0.25,           0.5),                   // w_m, SPEC 3; README
      .validate_every = pick(50,           100),                   // keep_best_policy (README)
      .twin_critics  = pick(false,          true),                  // README, "Stable guidance"
  };
  // clang-format on
}

// ---------------------------------------------------------------------------
// Small string helpers.

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

bool IsIdentifierChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

char ToLowerAscii(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

std::string ToLower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), ToLowerAscii);
  return out;
}

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return ToLowerAscii(x) == ToLowerAscii(y);
         });
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) {
    s.remove_prefix(1);
  }
  while (!s.empty() && IsSpace(s.back())) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> Split(std::string_view s, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t end = s.find(separator, start);
    parts.push_back(
        s.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) {
      return parts;
    }
    start = end + 1;
  }
}

std::string Join(const std::vector<std::string>& parts, std::string_view separator) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) {
      out += separator;
    }
    out += parts[i];
  }
  return out;
}

std::string Quote(std::string_view s) {
  std::string quoted;
  quoted.reserve(s.size() + 2);
  quoted += '"';
  quoted += s;
  quoted += '"';
  return quoted;
}

// Shortest text that reads back to the same value ("-1", "0.0001", "nan").
template <typename T>
std::string Format(T value) {
  if constexpr (std::is_floating_point_v<T>) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    return std::string(buffer, result.ptr);
  } else {
    return std::to_string(value);
  }
}

// ---------------------------------------------------------------------------
// Schema walking.

// Calls fn(field, dotted path) for every field reachable from `type`, parents
// before children. Depth-limited so a recursive schema cannot loop.
void ForEachField(const pb::Descriptor* type, const std::string& prefix, int depth,
                  const std::function<void(const FD*, const std::string&)>& fn) {
  if (depth > 16) {
    return;
  }
  for (int i = 0; i < type->field_count(); ++i) {
    const FD* field = type->field(i);
    const std::string path = prefix.empty() ? field->name() : prefix + "." + field->name();
    fn(field, path);
    if (field->cpp_type() == FD::CPPTYPE_MESSAGE) {
      ForEachField(field->message_type(), path, depth + 1, fn);
    }
  }
}

// Dotted path (from RunConfig) of the unique field selected by `matches`, or
// nullopt if none or several fields match.
std::optional<std::string> UniqueFieldPath(const std::function<bool(const FD*)>& matches) {
  std::optional<std::string> found;
  int count = 0;
  ForEachField(RunConfig::descriptor(), "", 0, [&](const FD* field, const std::string& path) {
    if (matches(field)) {
      ++count;
      found = path;
    }
  });
  return count == 1 ? found : std::nullopt;
}

// "double", "int32", ... or "enum RewardMode: PAPER, PBRS" (value 0, the
// UNSPECIFIED placeholder, is not offered).
std::string TypeDescription(const FD* field) {
  if (field->cpp_type() != FD::CPPTYPE_ENUM) {
    return field->type_name();
  }
  const pb::EnumDescriptor* type = field->enum_type();
  std::vector<std::string> names;
  for (int i = 0; i < type->value_count(); ++i) {
    if (type->value(i)->number() != 0) {
      names.push_back(type->value(i)->name());
    }
  }
  return "enum " + type->name() + ": " + Join(names, ", ");
}

// Fills every unset singular field below `message` with its schema default.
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
      // A schema change without a matching entry in the task table above.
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

// ---------------------------------------------------------------------------
// Parsing override values.

struct EnumNumber {
  int number;
};
using Scalar = std::variant<int32_t, int64_t, uint32_t, uint64_t, double, float, bool, EnumNumber,
                            std::string>;

template <typename T>
std::optional<T> ParseNumber(std::string_view text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (text.empty() || result.ec != std::errc() || result.ptr != end) {
    return std::nullopt;
  }
  return value;
}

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
      if (EqualsIgnoreCase(text, "true") || text == "1") {
        return Scalar(true);
      }
      if (EqualsIgnoreCase(text, "false") || text == "0") {
        return Scalar(false);
      }
      return std::nullopt;
    case FD::CPPTYPE_ENUM: {
      const pb::EnumDescriptor* type = field->enum_type();
      for (int i = 0; i < type->value_count(); ++i) {
        if (EqualsIgnoreCase(type->value(i)->name(), text)) {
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
  const std::string type_text = (field->is_repeated() ? "list of " : "") + TypeDescription(field);
  return Status::Error("bad value " + Quote(value) + " for " + path + " (" + type_text + ")");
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

// ---------------------------------------------------------------------------
// Config file errors.

// Records the parser's errors (0-based line, tab-expanded column).
class RecordingErrorCollector : public pb::io::ErrorCollector {
 public:
  struct Error {
    int line;
    int column;
    std::string message;
  };

  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    errors_.push_back({line, column, message});
  }
  // Warnings (e.g. deprecated fields) do not fail a load.
  void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}

  const std::vector<Error>& errors() const { return errors_; }

 private:
  std::vector<Error> errors_;
};

// Matches `text` against `pattern`, where each '*' stands for a run of
// characters without '"' and is appended to `captures`. Recognises the
// parser's wording; if protobuf rewords, messages fall back to the raw text.
bool MatchPattern(std::string_view text, std::string_view pattern,
                  std::vector<std::string>* captures) {
  size_t t = 0;
  for (const char p : pattern) {
    if (p == '*') {
      const size_t end = text.find('"', t);
      if (end == std::string_view::npos) {
        return false;
      }
      captures->emplace_back(text.substr(t, end - t));
      t = end;
    } else {
      if (t >= text.size() || text[t] != p) {
        return false;
      }
      ++t;
    }
  }
  return t == text.size();
}

// The part of a text-format line before a '#' comment (quotes respected).
std::string_view CodePart(std::string_view line) {
  char quote = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote != 0) {
      if (c == '\\') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      return line.substr(0, i);
    }
  }
  return line;
}

// Byte index in `line` of the tokenizer's column (tabs advance to a multiple of 8).
int ByteColumn(std::string_view line, int tokenizer_column) {
  int column = 0;
  size_t i = 0;
  for (; i < line.size() && column < tokenizer_column; ++i) {
    column = line[i] == '\t' ? (column / 8 + 1) * 8 : column + 1;
  }
  return static_cast<int>(i);
}

// The parser reports an error at the token AFTER the offending one, which for
// a bad enum value can be lines later. Moves (line, column) back to the last
// whole-word occurrence of `token` before it, outside comments, if any.
void AnchorOnToken(const std::vector<std::string_view>& lines, std::string_view token, int* line,
                   int* column) {
  if (token.empty()) {
    return;
  }
  for (int l = std::min(*line, static_cast<int>(lines.size()) - 1); l >= 0; --l) {
    const std::string_view code = CodePart(lines[static_cast<size_t>(l)]);
    const size_t limit =
        l == *line ? std::min(code.size(), static_cast<size_t>(*column)) : code.size();
    const std::string_view searched = code.substr(0, limit);
    for (size_t pos = searched.rfind(token); pos != std::string_view::npos;
         pos = pos == 0 ? std::string_view::npos : searched.rfind(token, pos - 1)) {
      const size_t end = pos + token.size();
      const bool starts_word = pos == 0 || !IsIdentifierChar(code[pos - 1]);
      const bool ends_word = end >= code.size() || !IsIdentifierChar(code[end]);
      if (starts_word && ends_word) {
        *line = l;
        *column = static_cast<int>(pos);
        return;
      }
    }
  }
}

// "<path>:<line>:<column>: <what>" for one parser error, with 1-based line and
// byte column, and the field named by its dotted path where the parser's
// message allows.
std::string DescribeParseError(const std::string& path, const std::vector<std::string_view>& lines,
                               const RecordingErrorCollector::Error& error) {
  int line = error.line;
  int column = error.column;
  if (line >= 0 && static_cast<size_t>(line) < lines.size()) {
    column = ByteColumn(lines[static_cast<size_t>(line)], column);
  }
  std::string what = error.message;
  std::vector<std::string> unknown_field;  // {message type, field name}
  std::vector<std::string> bad_enum;       // {value, field name}
  if (MatchPattern(error.message, "Message type \"*\" has no field named \"*\".", &unknown_field)) {
    const std::string& type_name = unknown_field[0];
    const std::string& field_name = unknown_field[1];
    std::string parent;
    if (type_name != RunConfig::descriptor()->full_name()) {
      parent = UniqueFieldPath([&](const FD* f) {
                 return f->cpp_type() == FD::CPPTYPE_MESSAGE &&
                        f->message_type()->full_name() == type_name;
               }).value_or(type_name);
    }
    what = "unknown field " + Quote(parent.empty() ? field_name : parent + "." + field_name);
    AnchorOnToken(lines, field_name, &line, &column);
  } else if (MatchPattern(error.message, "Unknown enumeration value of \"*\" for field \"*\".",
                          &bad_enum)) {
    const std::string& value = bad_enum[0];
    const std::string& field_name = bad_enum[1];
    const FD* enum_field = nullptr;
    const std::optional<std::string> field_path = UniqueFieldPath([&](const FD* f) {
      const bool match = f->cpp_type() == FD::CPPTYPE_ENUM && f->name() == field_name;
      if (match) {
        enum_field = f;
      }
      return match;
    });
    what = "bad value " + Quote(value) + " for " + field_path.value_or(field_name);
    if (field_path) {
      what += " (" + TypeDescription(enum_field) + ")";
    }
    AnchorOnToken(lines, value, &line, &column);
  } else if (what.size() >= 5 && what.compare(what.size() - 5, 5, "got: ") == 0) {
    what += "end of file";
  }
  return path + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + what;
}

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

StatusOr<std::string> ReadFile(const std::string& path) {
  const std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    return Status::Error("cannot open config file " + Quote(path) + ": " + std::strerror(errno));
  }
  std::string contents;
  char buffer[4096];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) {
    contents.append(buffer, n);
  }
  if (std::ferror(file.get())) {
    return Status::Error("cannot read config file " + Quote(path) + ": " + std::strerror(errno));
  }
  return contents;
}

// ---------------------------------------------------------------------------
// Validation.

// Collects range problems. Non-finite doubles are reported once by
// CheckFinite, so the range checks skip them.
class Problems {
 public:
  void Add(std::string problem) { problems_.push_back(std::move(problem)); }

  template <typename T>
  void Above(std::string_view name, T value, T bound) {
    if (!Finite(value) || value > bound) {
      return;
    }
    Add(std::string(name) + " must be > " + Format(bound) + " (got " + Format(value) + ")");
  }
  template <typename T>
  void AtLeast(std::string_view name, T value, T bound) {
    if (!Finite(value) || value >= bound) {
      return;
    }
    Add(std::string(name) + " must be >= " + Format(bound) + " (got " + Format(value) + ")");
  }
  // value in [low, high]
  template <typename T>
  void Closed(std::string_view name, T value, T low, T high) {
    if (!Finite(value) || (value >= low && value <= high)) {
      return;
    }
    Add(std::string(name) + " must be in [" + Format(low) + ", " + Format(high) + "] (got " +
        Format(value) + ")");
  }
  // value in (low, high]
  template <typename T>
  void OpenClosed(std::string_view name, T value, T low, T high) {
    if (!Finite(value) || (value > low && value <= high)) {
      return;
    }
    Add(std::string(name) + " must be in (" + Format(low) + ", " + Format(high) + "] (got " +
        Format(value) + ")");
  }
  // value in [low, high)
  template <typename T>
  void ClosedOpen(std::string_view name, T value, T low, T high) {
    if (!Finite(value) || (value >= low && value < high)) {
      return;
    }
    Add(std::string(name) + " must be in [" + Format(low) + ", " + Format(high) + ") (got " +
        Format(value) + ")");
  }

  Status Result() const {
    return problems_.empty() ? Status::Ok() : Status::Error(Join(problems_, "; "));
  }

 private:
  template <typename T>
  static bool Finite(T value) {
    if constexpr (std::is_floating_point_v<T>) {
      return std::isfinite(value);
    } else {
      return true;
    }
  }

  std::vector<std::string> problems_;
};

// Every double / float anywhere in `message` must be finite.
void CheckFinite(const pb::Message& message, const std::string& prefix, Problems* problems) {
  const pb::Descriptor* type = message.GetDescriptor();
  const pb::Reflection* r = message.GetReflection();
  for (int i = 0; i < type->field_count(); ++i) {
    const FD* field = type->field(i);
    const std::string path = prefix.empty() ? field->name() : prefix + "." + field->name();
    const int count = field->is_repeated() ? r->FieldSize(message, field) : 1;
    for (int j = 0; j < count; ++j) {
      const std::string name = field->is_repeated() ? path + "[" + std::to_string(j) + "]" : path;
      double value = 0.0;
      switch (field->cpp_type()) {
        case FD::CPPTYPE_MESSAGE:
          CheckFinite(field->is_repeated() ? r->GetRepeatedMessage(message, field, j)
                                           : r->GetMessage(message, field),
                      name, problems);
          continue;
        case FD::CPPTYPE_DOUBLE:
          value = field->is_repeated() ? r->GetRepeatedDouble(message, field, j)
                                       : r->GetDouble(message, field);
          break;
        case FD::CPPTYPE_FLOAT:
          value = field->is_repeated() ? r->GetRepeatedFloat(message, field, j)
                                       : r->GetFloat(message, field);
          break;
        default:
          continue;
      }
      if (!std::isfinite(value)) {
        problems->Add(name + " must be finite (got " + Format(value) + ")");
      }
    }
  }
}

void CheckHidden(std::string_view name, const pb::RepeatedField<int32_t>& sizes,
                 Problems* problems) {
  if (sizes.empty()) {
    problems->Add(std::string(name) + " must not be empty");
    return;
  }
  for (int i = 0; i < sizes.size(); ++i) {
    problems->Closed(std::string(name) + "[" + std::to_string(i) + "]", sizes.Get(i), 1, 4096);
  }
}

std::string EnumName(const pb::EnumDescriptor* type, int number, std::string_view unspecified) {
  if (number == 0) {
    return std::string(unspecified);
  }
  const pb::EnumValueDescriptor* value = type->FindValueByNumber(number);
  return value == nullptr ? std::string(unspecified) : ToLower(value->name());
}

template <typename Enum>
StatusOr<Enum> ParseEnumName(const pb::EnumDescriptor* type, std::string_view name,
                             std::string_view what) {
  std::vector<std::string> expected;
  for (int i = 0; i < type->value_count(); ++i) {
    const pb::EnumValueDescriptor* value = type->value(i);
    if (value->number() == 0) {
      continue;
    }
    if (EqualsIgnoreCase(value->name(), name)) {
      return static_cast<Enum>(value->number());
    }
    expected.push_back(ToLower(value->name()));
  }
  return Status::Error("unknown " + std::string(what) + " " + Quote(name) + " (expected " +
                       Join(expected, " or ") + ")");
}

}  // namespace

// ---------------------------------------------------------------------------

RunConfig DefaultConfig(Task task) {
  RunConfig cfg;
  cfg.set_task(task);
  ResolveDefaults(&cfg);
  return cfg;
}

void ResolveDefaults(RunConfig* cfg) {
  const TaskDefaults d = TaskDefaultsFor(cfg->task());

  EnvConfig* env = cfg->mutable_env();
  if (!env->has_max_steps()) {
    env->set_max_steps(d.max_steps);
  }

  ScheduleConfig* schedule = cfg->mutable_schedule();
  if (!schedule->has_episodes()) {
    schedule->set_episodes(d.episodes);
  }
  if (!schedule->has_validate_every_episodes()) {
    schedule->set_validate_every_episodes(d.validate_every);
  }

  ReplayConfig* replay = cfg->mutable_replay();
  if (!replay->has_learn_every()) {
    replay->set_learn_every(d.learn_every);
  }
  if (!replay->has_batch_size()) {
    replay->set_batch_size(d.batch_size);
  }
  if (!replay->has_capacity()) {
    replay->set_capacity(d.capacity);
  }
  if (!replay->has_min_size()) {
    replay->set_min_size(replay->batch_size());
  }
  if (!replay->has_samples_per_insert_tolerance()) {
    replay->set_samples_per_insert_tolerance(16.0 * replay->batch_size());
  }

  AgentConfig* agent = cfg->mutable_agent();
  if (!agent->has_twin_critics()) {
    agent->set_twin_critics(d.twin_critics);
  }
  if (agent->actor_hidden_size() == 0) {
    agent->mutable_actor_hidden()->Add(d.actor_hidden.begin(), d.actor_hidden.end());
  }
  if (agent->critic_hidden_size() == 0) {
    agent->mutable_critic_hidden()->Add(d.critic_hidden.begin(), d.critic_hidden.end());
  }

  RewardConfig* reward = cfg->mutable_reward();
  if (!reward->has_mode()) {
    reward->set_mode(d.reward_mode);
  }
  if (!reward->has_w_heading()) {
    reward->set_w_heading(d.w_heading);
  }
  if (!reward->has_w_distance()) {
    reward->set_w_distance(d.w_distance);
  }
  if (!reward->has_w_manoeuvre()) {
    reward->set_w_manoeuvre(d.w_manoeuvre);
  }

  FillSchemaDefaults(cfg);
}

StatusOr<RunConfig> LoadConfigFile(const std::string& path) {
  StatusOr<std::string> text = ReadFile(path);
  if (!text.ok()) {
    return text.status();
  }

  RecordingErrorCollector errors;
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  RunConfig cfg;
  if (parser.ParseFromString(*text, &cfg)) {
    return cfg;
  }

  const std::vector<std::string_view> lines = Split(*text, '\n');
  std::vector<std::string> messages;
  for (const RecordingErrorCollector::Error& error : errors.errors()) {
    messages.push_back(DescribeParseError(path, lines, error));
  }
  if (messages.empty()) {
    messages.push_back(path + ": cannot parse config file");
  }
  return Status::Error(Join(messages, "; "));
}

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
  const std::vector<std::string_view> parts = Split(path, '.');
  for (size_t i = 0; i < parts.size(); ++i) {
    const FD* field = type == nullptr ? nullptr : type->FindFieldByName(std::string(parts[i]));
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

Status Validate(const RunConfig& cfg) {
  Problems p;
  CheckFinite(cfg, "", &p);

  if (cfg.task() == TASK_UNSPECIFIED) {
    p.Add("task must be turn_round or guidance (got " + TaskName(cfg.task()) + ")");
  }

  const EnvConfig& env = cfg.env();
  p.Above("env.airspace_size_m", env.airspace_size_m(), 0.0);
  p.Above("env.speed_mps", env.speed_mps(), 0.0);
  p.Above("env.ny_max_g", env.ny_max_g(), 0.0);
  p.Above("env.gravity_mps2", env.gravity_mps2(), 0.0);
  p.Above("env.step_s", env.step_s(), 0.0);
  p.OpenClosed("env.win_heading_deg", env.win_heading_deg(), 0.0, 180.0);
  p.AtLeast("env.turn_round_min_target_m", env.turn_round_min_target_m(), 0.0);
  p.Above("env.drop_radius_m", env.drop_radius_m(), 0.0);
  p.Above("env.edge_ray_range_m", env.edge_ray_range_m(), 0.0);
  p.AtLeast("env.guidance_min_range_m", env.guidance_min_range_m(), 0.0);
  p.Above("env.guidance_max_range_m", env.guidance_max_range_m(), 0.0);
  if (env.guidance_min_range_m() >= env.guidance_max_range_m()) {
    p.Add("env.guidance_min_range_m must be < env.guidance_max_range_m (got " +
          Format(env.guidance_min_range_m()) + " >= " + Format(env.guidance_max_range_m()) + ")");
  }
  // A start-to-target distance at least the diagonal cannot be sampled.
  const double diagonal = std::sqrt(2.0) * env.airspace_size_m();
  if (std::isfinite(diagonal) && env.airspace_size_m() > 0.0) {
    if (env.turn_round_min_target_m() >= diagonal) {
      p.Add("env.turn_round_min_target_m must be < the airspace diagonal " + Format(diagonal) +
            " (got " + Format(env.turn_round_min_target_m()) + ")");
    }
    if (env.guidance_min_range_m() >= diagonal) {
      p.Add("env.guidance_min_range_m must be < the airspace diagonal " + Format(diagonal) +
            " (got " + Format(env.guidance_min_range_m()) + ")");
    }
  }
  p.AtLeast("env.max_steps", env.max_steps(), 1);

  const RewardConfig& reward = cfg.reward();
  if (reward.mode() == REWARD_MODE_UNSPECIFIED) {
    p.Add("reward.mode must be paper or pbrs (got " + RewardModeName(reward.mode()) + ")");
  }
  p.Closed("reward.win_reward", reward.win_reward(), 0.0, 1e3);
  p.Closed("reward.w_heading", reward.w_heading(), 0.0, 1e3);
  p.Closed("reward.w_distance", reward.w_distance(), 0.0, 1e3);
  p.Closed("reward.w_manoeuvre", reward.w_manoeuvre(), 0.0, 1e3);
  p.Closed("reward.w_smoothness", reward.w_smoothness(), 0.0, 1e3);
  p.Closed("reward.out_of_bounds_penalty", reward.out_of_bounds_penalty(), 0.0, 1e3);

  const AgentConfig& agent = cfg.agent();
  CheckHidden("agent.actor_hidden", agent.actor_hidden(), &p);
  CheckHidden("agent.critic_hidden", agent.critic_hidden(), &p);
  p.OpenClosed("agent.actor_lr", agent.actor_lr(), 0.0, 1.0);
  p.OpenClosed("agent.critic_lr", agent.critic_lr(), 0.0, 1.0);
  p.Closed("agent.gamma", agent.gamma(), 0.0, 1.0);
  p.OpenClosed("agent.tau", agent.tau(), 0.0, 1.0);
  p.ClosedOpen("agent.adam_beta1", agent.adam_beta1(), 0.0, 1.0);
  p.ClosedOpen("agent.adam_beta2", agent.adam_beta2(), 0.0, 1.0);
  p.Above("agent.adam_eps", agent.adam_eps(), 0.0);
  p.AtLeast("agent.policy_delay", agent.policy_delay(), 1);
  p.AtLeast("agent.target_noise", agent.target_noise(), 0.0);
  p.AtLeast("agent.target_noise_clip", agent.target_noise_clip(), 0.0);
  p.AtLeast("agent.grad_clip_norm", agent.grad_clip_norm(), 0.0);
  p.Above("agent.reward_scale", agent.reward_scale(), 0.0);
  p.Closed("agent.policy_smoothness", agent.policy_smoothness(), 0.0, 1e3);

  const NoiseConfig& noise = cfg.noise();
  p.AtLeast("noise.kappa", noise.kappa(), 0.0);
  p.AtLeast("noise.sigma", noise.sigma(), 0.0);
  p.Above("noise.dt", noise.dt(), 0.0);

  const ReplayConfig& replay = cfg.replay();
  p.AtLeast("replay.alpha", replay.alpha(), 0.0);
  p.Closed("replay.beta0", replay.beta0(), 0.0, 1.0);
  p.AtLeast("replay.beta_increment", replay.beta_increment(), 0.0);
  p.Above("replay.priority_eps", replay.priority_eps(), 0.0);
  p.AtLeast("replay.capacity", replay.capacity(), 1);
  p.AtLeast("replay.batch_size", replay.batch_size(), 1);
  if (replay.batch_size() > replay.capacity()) {
    p.Add("replay.batch_size must be <= replay.capacity (got " + Format(replay.batch_size()) +
          " > " + Format(replay.capacity()) + ")");
  } else if (replay.batch_size() > 4096) {
    p.Add("replay.batch_size must be <= 4096, the wire bound of a sample batch (got " +
          Format(replay.batch_size()) + ")");
  }
  // The wire bound of idl/airdrop.idl (MAX_BATCH transitions per message).
  p.Closed("replay.max_batch_transitions", replay.max_batch_transitions(), 1, 4096);
  p.Closed("replay.max_stream_gap", replay.max_stream_gap(), 0.0, 1e12);
  p.AtLeast("replay.learn_every", replay.learn_every(), 1);
  // Only meaningful when [batch_size, capacity] is not empty (reported above).
  if (replay.batch_size() <= replay.capacity() &&
      (replay.min_size() < replay.batch_size() || replay.min_size() > replay.capacity())) {
    p.Add("replay.min_size must be in [replay.batch_size, replay.capacity] = [" +
          Format(replay.batch_size()) + ", " + Format(replay.capacity()) + "] (got " +
          Format(replay.min_size()) + ")");
  }
  p.AtLeast("replay.samples_per_insert_tolerance", replay.samples_per_insert_tolerance(), 0.0);

  const ScheduleConfig& schedule = cfg.schedule();
  p.AtLeast("schedule.episodes", schedule.episodes(), 1);
  p.Closed("schedule.envs_per_actor", schedule.envs_per_actor(), 1, 65536);
  p.AtLeast("schedule.log_every_episodes", schedule.log_every_episodes(), 1);
  p.AtLeast("schedule.validate_every_episodes", schedule.validate_every_episodes(), 0);
  if (schedule.keep_best_policy() && schedule.validate_every_episodes() == 0) {
    p.Add(
        "schedule.keep_best_policy needs schedule.validate_every_episodes > 0 (set one, or "
        "schedule.keep_best_policy=false for the final policy)");
  }
  p.AtLeast("schedule.validate_episodes", schedule.validate_episodes(), 1);
  p.AtLeast("schedule.checkpoint_period_s", schedule.checkpoint_period_s(), 0.0);
  p.Closed("schedule.checkpoint_every_fraction", schedule.checkpoint_every_fraction(), 0.0, 1.0);

  p.AtLeast("eval.episodes", cfg.eval().episodes(), 1);

  return p.Result();
}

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
    return Status::Error(Join(errors, "; "));
  }

  ResolveDefaults(&cfg);
  const Status valid = Validate(cfg);
  if (!valid.ok()) {
    return valid;
  }
  return cfg;
}

std::string ToText(const RunConfig& cfg) {
  std::string text;
  AIRDROP_CHECK(pb::TextFormat::PrintToString(cfg, &text));
  return text;
}

std::string ToJson(const RunConfig& cfg) {
  pb::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  const auto status = pb::util::MessageToJsonString(cfg, &json, options);
  AIRDROP_CHECK(status.ok());
  return json;
}

std::string TaskName(Task task) { return EnumName(Task_descriptor(), task, "unspecified"); }

StatusOr<Task> ParseTask(std::string_view name) {
  return ParseEnumName<Task>(Task_descriptor(), name, "task");
}

std::string RewardModeName(RewardMode mode) {
  return EnumName(RewardMode_descriptor(), mode, "unspecified");
}

StatusOr<RewardMode> ParseRewardMode(std::string_view name) {
  return ParseEnumName<RewardMode>(RewardMode_descriptor(), name, "reward mode");
}

}  // namespace airdrop::config
