// Configuration files: LoadConfigFile(), ToText() and ToJson()
// (common/config/config.h).
//
// A file is read twice. First a schema check walks its tokens against the
// RunConfig schema and describes, in the configuration's own terms, what it
// finds wrong: unknown fields by their dotted path, values that are not of
// the field's type, fields set twice, a section the file never closes. Then
// protobuf's text-format parser reads it; its errors (syntax the schema check
// does not know) are reported as the parser words them, with the file, line
// and column it records. Nothing here reads the parser's messages.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/file_io.h"
#include "common/base/strings.h"
#include "common/config/config.h"
#include "common/config/config_reflect.h"

namespace airdrop::config {
namespace {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;
using Tokenizer = pb::io::Tokenizer;
using strings::Quote;

// Records the errors of protobuf's tokenizer or parser with their positions
// (0-based line, column with tabs advancing to a multiple of 8). Warnings
// (e.g. deprecated fields) do not fail a load.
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
  void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}

  const std::vector<Error>& errors() const { return errors_; }

 private:
  std::vector<Error> errors_;
};

// "<path>:<line>:<column>" with 1-based line and byte column, from the
// tokenizer's 0-based line and tab-expanded column.
class Positions {
 public:
  Positions(const std::string& path, std::string_view text)
      : path_(path), lines_(strings::Split(text, '\n')) {}

  std::string At(int line, int column) const {
    if (line >= 0 && static_cast<size_t>(line) < lines_.size()) {
      column = ByteColumn(lines_[static_cast<size_t>(line)], column);
    }
    return path_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1);
  }

 private:
  static int ByteColumn(std::string_view line, int tokenizer_column) {
    int column = 0;
    size_t i = 0;
    for (; i < line.size() && column < tokenizer_column; ++i) {
      column = line[i] == '\t' ? (column / 8 + 1) * 8 : column + 1;
    }
    return static_cast<int>(i);
  }

  std::string path_;
  std::vector<std::string_view> lines_;
};

// The schema check. It knows the part of the text format a configuration
// uses: fields, sections in { } or < > (with or without ':'), scalar values
// (a leading '-', adjacent strings) and [lists] of them, ',' or ';' after a
// field. On anything else (extensions, lists of sections, a token the
// tokenizer refuses) it stops and leaves the rest of the file to the parser,
// so it never rejects what the parser would accept.
class SchemaCheck {
 public:
  SchemaCheck(std::string_view text, const Positions& positions)
      : input_(text.data(), static_cast<int>(text.size())),
        tokenizer_(&input_, &tokenizer_errors_),
        positions_(positions) {
    // As protobuf's text-format parser sets its tokenizer.
    tokenizer_.set_allow_f_after_float(true);
    tokenizer_.set_comment_style(Tokenizer::SH_COMMENT_STYLE);
  }

  // The problems found, each "<path>:<line>:<column>: <what>".
  std::vector<std::string> Run() {
    if (Next()) {
      Fields(RunConfig::descriptor(), "", "", "");
    }
    return problems_;
  }

 private:
  const Tokenizer::Token& Current() { return tokenizer_.current(); }
  bool AtEnd() { return Current().type == Tokenizer::TYPE_END; }
  bool At(const char* symbol) {
    return Current().type == Tokenizer::TYPE_SYMBOL && Current().text == symbol;
  }
  // Advances; false (stop) once the tokenizer reports an error.
  bool Next() {
    tokenizer_.Next();
    return tokenizer_errors_.errors().empty();
  }
  void Report(int line, int column, const std::string& what) {
    problems_.push_back(positions_.At(line, column) + ": " + what);
  }

  // The fields of a section of `type` at `prefix` up to its `closing`
  // delimiter ("" for the file's top level), opened at `opened`. Returns
  // false to stop the check.
  bool Fields(const pb::Descriptor* type, const std::string& prefix, const char* closing,
              const std::string& opened) {
    std::map<const FD*, int> seen;  // singular field -> 1-based line it was first set on
    while (true) {
      if (AtEnd()) {
        if (*closing != '\0') {
          Report(Current().line, Current().column,
                 "end of file inside section " + Quote(prefix) + " (opened at " + opened +
                     "): missing " + Quote(closing));
          return false;
        }
        return true;
      }
      if (*closing != '\0' && At(closing)) {
        return Next();
      }
      if (Current().type != Tokenizer::TYPE_IDENTIFIER) {
        return false;  // Syntax: the parser's to report.
      }
      const std::string name = Current().text;
      const int line = Current().line;
      const int column = Current().column;
      const FD* field = type->FindFieldByName(name);
      const std::string path = prefix.empty() ? name : prefix + "." + name;
      if (!Next()) {
        return false;
      }
      if (field == nullptr) {
        Report(line, column, "unknown field " + Quote(path));
        if (!SkipValue()) {
          return false;
        }
      } else {
        if (!field->is_repeated()) {
          const auto [first, inserted] = seen.emplace(field, line + 1);
          if (!inserted) {
            Report(line, column,
                   path + " is set twice (first on line " + std::to_string(first->second) + ")");
          }
        }
        if (!(field->cpp_type() == FD::CPPTYPE_MESSAGE ? Section(field, path)
                                                       : ScalarField(field, path))) {
          return false;
        }
      }
      if ((At(",") || At(";")) && !Next()) {
        return false;
      }
    }
  }

  bool Section(const FD* field, const std::string& path) {
    if (field->is_repeated() || (At(":") && !Next())) {
      return false;  // No repeated sections in the schema: leave it to the parser.
    }
    const char* closing = At("{") ? "}" : At("<") ? ">" : nullptr;
    if (closing == nullptr) {
      return false;
    }
    const std::string opened = positions_.At(Current().line, Current().column);
    return Next() && Fields(field->message_type(), path, closing, opened);
  }

  bool ScalarField(const FD* field, const std::string& path) {
    if (!At(":") || !Next()) {
      return false;
    }
    if (!At("[")) {
      return Value(field, path);
    }
    if (!field->is_repeated() || !Next()) {
      return false;
    }
    if (At("]")) {
      return Next();
    }
    while (true) {
      if (!Value(field, path)) {
        return false;
      }
      if (At("]")) {
        return Next();
      }
      if (!At(",") || !Next()) {
        return false;
      }
    }
  }

  // Checks and consumes one value of `field`.
  bool Value(const FD* field, const std::string& path) {
    const int line = Current().line;
    const int column = Current().column;
    const bool negative = At("-");
    if (negative && !Next()) {
      return false;
    }
    if (AtEnd()) {
      Report(line, column, "end of file where the value of " + path + " should be");
      return false;
    }
    const Tokenizer::Token token = Current();
    if (token.type == Tokenizer::TYPE_SYMBOL) {
      return false;  // Syntax, e.g. "actor_lr: }": the parser's to report.
    }
    if (!ValueFits(field, token, negative)) {
      Report(line, column,
             "bad value " + Quote((negative ? "-" : "") + token.text) + " for " + path + " (" +
                 reflect::TypeDescription(field) + ")");
    }
    if (!Next()) {
      return false;
    }
    while (token.type == Tokenizer::TYPE_STRING && Current().type == Tokenizer::TYPE_STRING) {
      if (!Next()) {  // Adjacent strings are one value.
        return false;
      }
    }
    return true;
  }

  // Whether the text format accepts `token` (after a '-' if `negative`) as
  // a value of `field`, by the parser's rules.
  static bool ValueFits(const FD* field, const Tokenizer::Token& token, bool negative) {
    const bool integer = token.type == Tokenizer::TYPE_INTEGER;
    const bool identifier = token.type == Tokenizer::TYPE_IDENTIFIER;
    // The magnitude of an integer token, if it is one and at most `max`.
    auto magnitude_at_most = [&](uint64_t max, uint64_t* value) {
      return integer && Tokenizer::ParseInteger(token.text, max, value);
    };
    uint64_t value = 0;
    switch (field->cpp_type()) {
      case FD::CPPTYPE_DOUBLE:
      case FD::CPPTYPE_FLOAT: {
        if (integer || token.type == Tokenizer::TYPE_FLOAT) {
          return true;
        }
        const std::string word = strings::ToLower(token.text);
        return identifier && (word == "inf" || word == "infinity" || word == "nan");
      }
      case FD::CPPTYPE_INT32:
        return magnitude_at_most(negative ? uint64_t{1} << 31 : INT32_MAX, &value);
      case FD::CPPTYPE_INT64:
        return magnitude_at_most(negative ? uint64_t{1} << 63 : INT64_MAX, &value);
      case FD::CPPTYPE_UINT32:
        return !negative && magnitude_at_most(UINT32_MAX, &value);
      case FD::CPPTYPE_UINT64:
        return !negative && magnitude_at_most(UINT64_MAX, &value);
      case FD::CPPTYPE_BOOL:
        if (negative) {
          return false;
        }
        if (identifier) {
          const std::string& word = token.text;
          return word == "true" || word == "True" || word == "t" || word == "false" ||
                 word == "False" || word == "f";
        }
        return magnitude_at_most(1, &value);
      case FD::CPPTYPE_ENUM:
        if (identifier) {
          return !negative && field->enum_type()->FindValueByName(token.text) != nullptr;
        }
        if (!magnitude_at_most(negative ? uint64_t{1} << 31 : INT32_MAX, &value)) {
          return false;
        }
        return field->enum_type()->FindValueByNumber(
                   negative ? static_cast<int>(-static_cast<int64_t>(value))
                            : static_cast<int>(value)) != nullptr;
      case FD::CPPTYPE_STRING:
        return !negative && token.type == Tokenizer::TYPE_STRING;
      case FD::CPPTYPE_MESSAGE:
        break;
    }
    return false;
  }

  // Consumes the value of an unknown field: a section, a [list] or one
  // scalar. False to stop the check.
  bool SkipValue() {
    if (At(":") && !Next()) {
      return false;
    }
    if (At("{") || At("<") || At("[")) {
      return SkipBalanced();
    }
    if (At("-") && !Next()) {
      return false;
    }
    if (AtEnd() || Current().type == Tokenizer::TYPE_SYMBOL) {
      return false;
    }
    const bool is_string = Current().type == Tokenizer::TYPE_STRING;
    if (!Next()) {
      return false;
    }
    while (is_string && Current().type == Tokenizer::TYPE_STRING) {
      if (!Next()) {
        return false;
      }
    }
    return true;
  }

  // Consumes from an opening delimiter to its closing one.
  bool SkipBalanced() {
    int depth = 0;
    do {
      if (AtEnd()) {
        return false;
      }
      if (At("{") || At("<") || At("[")) {
        ++depth;
      } else if (At("}") || At(">") || At("]")) {
        --depth;
      }
      if (!Next()) {
        return false;
      }
    } while (depth > 0);
    return true;
  }

  pb::io::ArrayInputStream input_;
  RecordingErrorCollector tokenizer_errors_;
  Tokenizer tokenizer_;
  const Positions& positions_;
  std::vector<std::string> problems_;
};

}  // namespace

StatusOr<RunConfig> LoadConfigFile(const std::string& path) {
  std::string text;
  if (Status read = ReadFile(path, &text); !read.ok()) {
    return Status::Error("config file: " + read.message());
  }
  const Positions positions(path, text);

  const std::vector<std::string> problems = SchemaCheck(text, positions).Run();
  if (!problems.empty()) {
    return Status::Error(strings::Join(problems, "; "));
  }

  RecordingErrorCollector errors;
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  RunConfig cfg;
  if (parser.ParseFromString(text, &cfg)) {
    return cfg;
  }
  std::vector<std::string> messages;
  for (const RecordingErrorCollector::Error& error : errors.errors()) {
    messages.push_back(positions.At(error.line, error.column) + ": text format: " + error.message);
  }
  if (messages.empty()) {
    messages.push_back(path + ": cannot parse config file");
  }
  return Status::Error(strings::Join(messages, "; "));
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

}  // namespace airdrop::config
