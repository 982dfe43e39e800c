#include "spy/format.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace airdrop::dds::spy {
namespace {

template <typename Number>
void AppendNumber(std::string& out, Number value, Format format) {
  if constexpr (std::is_floating_point_v<Number>) {
    if (!std::isfinite(value)) {
      if (format == Format::kJson) {
        out += "null";
      } else {
        out += std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
      }
      return;
    }
  }
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (error == std::errc()) {
    out.append(buffer, end);
  }
}

// Builds one line, field by field, in either format.
class LineBuilder : public FieldLine {
 public:
  LineBuilder(std::string_view topic, Format format)
      : FieldLine(format, format == Format::kJson ? "{\"topic\":" + JsonQuote(topic)
                                                  : std::string(topic)) {}

  template <typename Number>
  LineBuilder& Scalar(std::string_view key, Number value) {
    Key(key);
    // uint8_t/octet would print as a character; widen every integer.
    if constexpr (std::is_integral_v<Number>) {
      AppendNumber(
          line_,
          static_cast<std::conditional_t<std::is_signed_v<Number>, std::int64_t, std::uint64_t>>(
              value),
          format_);
    } else {
      AppendNumber(line_, value, format_);
    }
    return *this;
  }

  LineBuilder& Bool(std::string_view key, bool value) {
    Key(key);
    line_ += value ? "true" : "false";
    return *this;
  }

  LineBuilder& String(std::string_view key, std::string_view value) {
    Key(key);
    line_ += JsonQuote(value);  // quoted in text too: strings may hold spaces
    return *this;
  }

  // An IDL enum: its enumerator's name (a JSON string; bare in text), or the
  // number if `name` is empty (a value this IDL does not know).
  LineBuilder& Enum(std::string_view key, std::string_view name, std::uint32_t value) {
    if (name.empty()) return Scalar(key, value);
    Key(key);
    line_ += format_ == Format::kJson ? JsonQuote(name) : std::string(name);
    return *this;
  }

  template <typename Element>
  LineBuilder& Array(std::string_view key, const std::vector<Element>& values) {
    Key(key);
    const std::size_t shown = values.size() < kPreviewValues ? values.size() : kPreviewValues;
    if (format_ == Format::kJson) {
      line_ += "{\"len\":";
      AppendNumber(line_, static_cast<std::uint64_t>(values.size()), format_);
      line_ += ",\"first\":[";
    } else {
      line_ += '[';
      AppendNumber(line_, static_cast<std::uint64_t>(values.size()), format_);
      line_ += ':';
    }
    for (std::size_t i = 0; i < shown; ++i) {
      if (format_ == Format::kJson && i > 0) {
        line_ += ',';
      }
      if (format_ == Format::kText) {
        line_ += ' ';
      }
      if constexpr (std::is_integral_v<Element>) {
        AppendNumber(
            line_,
            static_cast<std::conditional_t<std::is_signed_v<Element>, std::int64_t, std::uint64_t>>(
                values[i]),
            format_);
      } else {
        AppendNumber(line_, values[i], format_);
      }
    }
    if (format_ == Format::kJson) {
      line_ += "]}";
    } else {
      line_ += values.size() > shown ? " ...]" : "]";
    }
    return *this;
  }
};

}  // namespace

void FieldLine::Key(std::string_view key) {
  if (format_ == Format::kJson) {
    line_ += ',';
    line_ += JsonQuote(key);
    line_ += ':';
  } else {
    line_ += ' ';
    line_ += key;
    line_ += '=';
  }
}

std::string_view ControlCommandName(msg::ControlCommand command) {
  switch (command) {
    case msg::CONTROL_NONE:
      return "CONTROL_NONE";
    case msg::CONTROL_STOP:
      return "CONTROL_STOP";
    case msg::CONTROL_CHECKPOINT:
      return "CONTROL_CHECKPOINT";
  }
  return {};  // a number from a newer (or hostile) writer
}

std::string JsonQuote(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof(escaped), "\\u%04x", static_cast<unsigned char>(c));
          out += escaped;
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

std::string FormatSample(std::string_view topic, const msg::TransitionBatch& s, Format format) {
  return LineBuilder(topic, format)
      .String("actor_id", s.actor_id())
      .Scalar("actor_index", s.actor_index())
      .Scalar("sequence_number", s.sequence_number())
      .Scalar("task", s.task())
      .Scalar("state_dim", s.state_dim())
      .Scalar("count", s.count())
      .Scalar("weight_version", s.weight_version())
      .Array("states", s.states())
      .Array("actions", s.actions())
      .Array("rewards", s.rewards())
      .Array("next_states", s.next_states())
      .Array("terminals", s.terminals())
      .Array("priorities", s.priorities())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::SampleRequest& s, Format format) {
  return LineBuilder(topic, format)
      .Scalar("request_id", s.request_id())
      .Scalar("batch_size", s.batch_size())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::SampleBatch& s, Format format) {
  return LineBuilder(topic, format)
      .Scalar("request_id", s.request_id())
      .Scalar("state_dim", s.state_dim())
      .Scalar("count", s.count())
      .Scalar("beta", s.beta())
      .Array("keys", s.keys())
      .Array("states", s.states())
      .Array("actions", s.actions())
      .Array("rewards", s.rewards())
      .Array("next_states", s.next_states())
      .Array("terminals", s.terminals())
      .Array("weights", s.weights())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::PriorityUpdate& s, Format format) {
  return LineBuilder(topic, format)
      .Scalar("request_id", s.request_id())
      .Array("keys", s.keys())
      .Array("abs_td_errors", s.abs_td_errors())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::ActorWeights& s, Format format) {
  return LineBuilder(topic, format)
      .Scalar("version", s.version())
      .Scalar("task", s.task())
      .Array("layer_sizes", s.layer_sizes())
      .Array("activations", s.activations())
      .Array("params", s.params())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::EpisodeResult& s, Format format) {
  return LineBuilder(topic, format)
      .String("actor_id", s.actor_id())
      .Scalar("actor_index", s.actor_index())
      .Scalar("actor_episode", s.actor_episode())
      .Scalar("steps", s.steps())
      .Bool("win", s.win())
      .Bool("out_of_bounds", s.out_of_bounds())
      .Scalar("total_reward", s.total_reward())
      .Scalar("weight_version", s.weight_version())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::Control& s, Format format) {
  return LineBuilder(topic, format)
      .Enum("command", ControlCommandName(s.command()), static_cast<std::uint32_t>(s.command()))
      .Scalar("episodes_done", s.episodes_done())
      .String("reason", s.reason())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::ProcessStatus& s, Format format) {
  return LineBuilder(topic, format)
      .String("process", s.process())
      .String("role", s.role())
      .Scalar("index", s.index())
      .Scalar("uptime_s", s.uptime_s())
      .Scalar("steps", s.steps())
      .Scalar("episodes", s.episodes())
      .Scalar("wins", s.wins())
      .Scalar("transitions_sent", s.transitions_sent())
      .Scalar("transitions_received", s.transitions_received())
      .Scalar("transitions_dropped", s.transitions_dropped())
      .Scalar("batches_rejected", s.batches_rejected())
      .Scalar("weight_version", s.weight_version())
      .Scalar("queue_depth", s.queue_depth())
      .Scalar("table_size", s.table_size())
      .Scalar("samples_served", s.samples_served())
      .Scalar("rate", s.rate())
      .String("note", s.note())
      .Finish();
}

std::string FormatSample(std::string_view topic, const msg::StreamAck& s, Format format) {
  return LineBuilder(topic, format)
      .Scalar("stream", s.stream())
      .Scalar("consumer_incarnation", s.consumer_incarnation())
      .Array("producer_incarnations", s.producer_incarnations())
      .Array("next", s.next())
      .Finish();
}

}  // namespace airdrop::dds::spy
