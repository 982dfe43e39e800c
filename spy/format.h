// One-line renderings of airdrop samples for airdrop-spy: readable text or a
// JSON object. Every scalar field is shown in full; an array is shown as its
// length and its first kPreviewValues values. Pure functions; thread-safe.
//
// Text: `<topic> field=value ... array=[<len>: v0 v1 v2 v3 ...]`
// JSON: `{"topic":"<topic>","field":value,...,"array":{"len":N,"first":[...]}}`
//       (non-finite floats become null; strings are JSON-escaped).
// An enum field shows its IDL name (`command=CONTROL_STOP`, JSON
// `"command":"CONTROL_STOP"`), or its number if the IDL has no such value.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "idl/airdrop.h"

namespace airdrop::dds::spy {

inline constexpr std::size_t kPreviewValues = 4;

enum class Format { kText, kJson };

// `topic` is the short topic name (e.g. "transitions"), printed first.
std::string FormatSample(std::string_view topic, const msg::TransitionBatch& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::SampleRequest& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::SampleBatch& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::PriorityUpdate& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::ActorWeights& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::EpisodeResult& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::Control& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::ProcessStatus& sample, Format format);
std::string FormatSample(std::string_view topic, const msg::StreamAck& sample, Format format);

// The IDL name of `command` ("CONTROL_STOP"), or "" for a value the IDL
// does not define: the spy prints those as numbers.
std::string_view ControlCommandName(msg::ControlCommand command);

// `text` as a JSON string literal, quotes included.
std::string JsonQuote(std::string_view text);

// What every spy line shares (samples here, statistics in statistics.h):
// ` key=value` in text, `,"key":value` in JSON, and the closing brace.
class FieldLine {
 public:
  FieldLine(Format format, std::string start) : format_(format), line_(std::move(start)) {}
  std::string Finish() {
    if (format_ == Format::kJson) line_ += '}';
    return std::move(line_);
  }

 protected:
  void Key(std::string_view key);

  Format format_;
  std::string line_;
};

}  // namespace airdrop::dds::spy
