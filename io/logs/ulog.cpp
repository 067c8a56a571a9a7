// PX4 ULog reader. Implements PX4's "ULog File Format" (PX4-Autopilot docs/en/dev_log/ulog_file_format.md);
// the comments name its sections ("Header Section", "'B': Flag Bits Message", ...). What the reader
// decides where the spec leaves room is listed in ulog.hpp.
//
// One pass over the stream, in blocks of kReadBlockBytes: every message is framed from the block
// (a ULog message is at most 3 + 65535 bytes, so a block always holds a whole one after compaction)
// and decoded with memcpy. The summary keeps per topic only counts and timestamps; the topic read
// also appends the selected topic's rows to its columns.
#include "io/logs/ulog.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace quadtune::logs {
namespace {

constexpr std::string_view kMagic{"ULog\x01\x12\x35", 7};  // "Header Section": file magic
constexpr std::size_t kFileHeaderBytes = 16;                 // magic, version, timestamp
constexpr std::size_t kMessageHeaderBytes = 3;               // uint16 msg_size, uint8 msg_type
constexpr std::size_t kReadBlockBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxMsgIds = std::size_t{1} << 16;      // msg_id is a uint16
// Real logs have a few thousand fields over all their topics; this keeps a file of many tiny
// subscriptions of wide formats from claiming gigabytes of field names.
constexpr std::size_t kMaxFieldsPerLog = std::size_t{1} << 18;
constexpr std::uint8_t kIncompatDataAppended = 0x01;         // incompat_flags[0] bit 0
constexpr std::uint8_t kCompatDefaultParameters = 0x01;      // compat_flags[0] bit 0
// Divided, not multiplied by 1e-6: the correctly rounded seconds (112574307 us -> 112.574307 s).
constexpr double kMicrosecondsPerSecond = 1e6;
constexpr double kSecondsPerMillisecond = 1e-3;

// ---------------------------------------------------------------------------------------------------
// Bytes

/// "The format uses little endian memory layout for all binary types"; fields are not aligned.
template <typename T>
T LoadLittleEndian(const char* bytes) {
  T value;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&value, bytes, sizeof(T));
  } else {
    std::array<char, sizeof(T)> reversed;
    std::reverse_copy(bytes, bytes + sizeof(T), reversed.begin());
    std::memcpy(&value, reversed.data(), sizeof(T));
  }
  return value;
}

std::string Hex(std::string_view bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string text;
  text.reserve(bytes.size() * 2);
  for (const char c : bytes) {
    const auto byte = static_cast<unsigned char>(c);
    text += kDigits[byte >> 4];
    text += kDigits[byte & 0x0f];
  }
  return text;
}

/// Text from the file, made safe for a one-line message: quoted, non-printable bytes as \xNN, cut.
std::string Quoted(std::string_view text) {
  constexpr std::size_t kMaxShown = 80;
  std::string quoted = "'";
  for (const char c : text.substr(0, kMaxShown)) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      quoted += c;
    } else {
      quoted += "\\x" + Hex(std::string_view(&c, 1));
    }
  }
  if (text.size() > kMaxShown) quoted += "...";
  return quoted + "'";
}

std::string MessageTypeName(char type) {
  return Quoted(std::string_view(&type, 1)) + " (0x" + Hex(std::string_view(&type, 1)) + ")";
}

/// sum + a * b, saturated at the largest uint64 (sizes from a hostile file must not wrap).
std::uint64_t SaturatingMultiplyAdd(std::uint64_t sum, std::uint64_t a, std::uint64_t b) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  if (a != 0 && b > kMax / a) return kMax;
  return a * b > kMax - sum ? kMax : sum + a * b;
}

bool IsPadding(std::string_view field_name) { return field_name.starts_with("_padding"); }

// ---------------------------------------------------------------------------------------------------
// Errors and warnings: "FILE: byte OFFSET: expected ..., found ..."

class Reporter {
 public:
  explicit Reporter(std::string_view file_name) : file_name_(file_name) {}

  std::string Line(std::uint64_t offset, std::string_view text) const {
    return file_name_ + ": byte " + std::to_string(offset) + ": " + std::string(text);
  }

  [[noreturn]] void Fail(std::uint64_t offset, std::string_view expected, std::string_view found) const {
    throw LogFormatError(Line(offset, "expected " + std::string(expected) + ", found " + std::string(found)));
  }

 private:
  std::string file_name_;
};

// ---------------------------------------------------------------------------------------------------
// Input in large blocks

class ChunkedInput {
 public:
  explicit ChunkedInput(std::istream& in) : in_(in), buffer_(kReadBlockBytes) {}

  /// Makes at least `count` bytes available at the read position; false when the input ends first.
  bool Fill(std::size_t count) {
    if (available() >= count) return true;
    Compact(count);
    while (available() < count && !exhausted_) ReadBlock();
    return available() >= count;
  }

  /// Consumes `count` bytes (reading and dropping them: the input may be a pipe); false at the end.
  bool Skip(std::uint64_t count) {
    while (count > 0) {
      if (available() == 0 && !Fill(1)) return false;
      const std::size_t step = static_cast<std::size_t>(std::min<std::uint64_t>(count, available()));
      Consume(step);
      count -= step;
    }
    return true;
  }

  std::size_t available() const { return end_ - begin_; }
  const char* data() const { return buffer_.data() + begin_; }
  std::uint64_t offset() const { return offset_; }
  void Consume(std::size_t count) {
    begin_ += count;
    offset_ += count;
  }

 private:
  void Compact(std::size_t count) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, available());
    end_ -= begin_;
    begin_ = 0;
    if (buffer_.size() < count) buffer_.resize(count);
  }

  void ReadBlock() {
    in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
    const auto got = static_cast<std::size_t>(in_.gcount());
    if (got == 0) exhausted_ = true;
    end_ += got;
  }

  std::istream& in_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;
  std::uint64_t offset_ = 0;  ///< file offset of data()
  bool exhausted_ = false;
};

/// One framed message ("Definition & Data Section Message Header"): payload excludes the header.
struct Message {
  char type = 0;
  std::uint64_t offset = 0;  ///< of its header
  std::string_view payload;
};

/// Reads a message's fields in order; a length running past the end of the message is an error.
class PayloadCursor {
 public:
  PayloadCursor(const Message& message, const Reporter& reporter) : message_(message), reporter_(reporter) {}

  template <typename T>
  T Read(std::string_view what) {
    return LoadLittleEndian<T>(Take(sizeof(T), what).data());
  }

  std::string_view Take(std::size_t count, std::string_view what) {
    const std::size_t left = message_.payload.size() - position_;
    if (count > left) {
      reporter_.Fail(FieldOffset(),
                     std::to_string(count) + " bytes of " + std::string(what) + " in the " +
                         MessageTypeName(message_.type) + " message of " +
                         std::to_string(message_.payload.size()) + " bytes",
                     std::to_string(left) + " bytes left in it");
    }
    const std::string_view taken = message_.payload.substr(position_, count);
    position_ += count;
    return taken;
  }

  std::string_view Rest() { return Take(message_.payload.size() - position_, "the rest"); }
  std::uint64_t FieldOffset() const { return message_.offset + kMessageHeaderBytes + position_; }

 private:
  const Message& message_;
  const Reporter& reporter_;
  std::size_t position_ = 0;
};

// ---------------------------------------------------------------------------------------------------
// "Data types"

enum class BasicType : std::uint8_t {
  kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64, kFloat, kDouble, kBool, kChar
};

std::optional<BasicType> BasicTypeNamed(std::string_view name) {
  static const std::array<std::pair<std::string_view, BasicType>, 12> kNames{{
      {"int8_t", BasicType::kInt8}, {"uint8_t", BasicType::kUint8}, {"int16_t", BasicType::kInt16},
      {"uint16_t", BasicType::kUint16}, {"int32_t", BasicType::kInt32}, {"uint32_t", BasicType::kUint32},
      {"int64_t", BasicType::kInt64}, {"uint64_t", BasicType::kUint64}, {"float", BasicType::kFloat},
      {"double", BasicType::kDouble}, {"bool", BasicType::kBool}, {"char", BasicType::kChar}}};
  for (const auto& [type_name, type] : kNames) {
    if (type_name == name) return type;
  }
  return std::nullopt;
}

std::size_t BasicTypeBytes(BasicType type) {
  switch (type) {
    case BasicType::kInt8: case BasicType::kUint8: case BasicType::kBool: case BasicType::kChar: return 1;
    case BasicType::kInt16: case BasicType::kUint16: return 2;
    case BasicType::kInt32: case BasicType::kUint32: case BasicType::kFloat: return 4;
    case BasicType::kInt64: case BasicType::kUint64: case BasicType::kDouble: return 8;
  }
  return 1;
}

/// A field as a double. char as signed 8-bit and bool as its byte, as pyulog gives them.
double DecodeBasic(BasicType type, const char* bytes) {
  switch (type) {
    case BasicType::kInt8: case BasicType::kChar: return LoadLittleEndian<std::int8_t>(bytes);
    case BasicType::kUint8: case BasicType::kBool: return LoadLittleEndian<std::uint8_t>(bytes);
    case BasicType::kInt16: return LoadLittleEndian<std::int16_t>(bytes);
    case BasicType::kUint16: return LoadLittleEndian<std::uint16_t>(bytes);
    case BasicType::kInt32: return LoadLittleEndian<std::int32_t>(bytes);
    case BasicType::kUint32: return LoadLittleEndian<std::uint32_t>(bytes);
    case BasicType::kInt64: return static_cast<double>(LoadLittleEndian<std::int64_t>(bytes));
    case BasicType::kUint64: return static_cast<double>(LoadLittleEndian<std::uint64_t>(bytes));
    case BasicType::kFloat: return LoadLittleEndian<float>(bytes);
    case BasicType::kDouble: return LoadLittleEndian<double>(bytes);
  }
  return 0.0;
}

/// A scalar as exact text (integers in decimal, floats in their shortest round-trip form).
std::string FormatScalar(BasicType type, const char* bytes) {
  std::array<char, 64> text{};
  std::to_chars_result written{};
  char* const first = text.data();
  char* const last = text.data() + text.size();
  switch (type) {
    case BasicType::kFloat: written = std::to_chars(first, last, LoadLittleEndian<float>(bytes)); break;
    case BasicType::kDouble: written = std::to_chars(first, last, LoadLittleEndian<double>(bytes)); break;
    case BasicType::kUint64: written = std::to_chars(first, last, LoadLittleEndian<std::uint64_t>(bytes)); break;
    case BasicType::kInt64: written = std::to_chars(first, last, LoadLittleEndian<std::int64_t>(bytes)); break;
    default:
      written = std::to_chars(first, last, static_cast<std::int64_t>(DecodeBasic(type, bytes)));
      break;
  }
  return std::string(first, written.ptr);
}

/// A type as written in a format or key: `float`, `char[40]`, `esc_report[8]`.
struct TypeSpec {
  std::string_view base;
  std::uint64_t array_length = 1;
  bool is_array = false;
};

/// Splits `type[n]`; n must be 1..max_length (a larger array cannot fit in one message anyway).
TypeSpec ParseTypeSpec(std::string_view text, std::uint64_t max_length, std::uint64_t offset,
                       const Reporter& reporter) {
  const std::size_t open = text.find('[');
  if (open == std::string_view::npos) return {text, 1, false};
  const std::string_view digits = text.substr(open + 1, text.size() - open - 2);
  std::uint64_t length = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), length);
  if (open == 0 || text.back() != ']' || digits.empty() || error != std::errc() ||
      end != digits.data() + digits.size() || length == 0 || length > max_length) {
    reporter.Fail(offset, "a type 'name' or 'name[n]' with 1 <= n <= " + std::to_string(max_length),
                  Quoted(text));
  }
  return {text.substr(0, open), length, true};
}

// ---------------------------------------------------------------------------------------------------
// "'F': Format Message"

struct FormatField {
  std::string type_name;            ///< a basic type or the name of another format
  std::optional<BasicType> basic;
  std::uint64_t array_length = 1;
  std::string name;
};

struct Format {
  std::uint64_t offset = 0;  ///< of its 'F' message, for error lines
  std::vector<FormatField> fields;
};

/// `message_name:type field0;type[n] field1;` -> name and fields.
std::pair<std::string, Format> ParseFormat(const Message& message, std::uint64_t max_array_length,
                                           const Reporter& reporter) {
  const std::string_view text = message.payload;
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos || colon == 0) {
    reporter.Fail(message.offset, "a format 'message_name:type field;...'", Quoted(text));
  }
  Format format{.offset = message.offset, .fields = {}};
  std::string_view rest = text.substr(colon + 1);
  while (!rest.empty()) {
    const std::size_t semicolon = rest.find(';');
    const std::string_view field = rest.substr(0, semicolon);
    rest = semicolon == std::string_view::npos ? std::string_view() : rest.substr(semicolon + 1);
    if (field.empty()) continue;
    const std::size_t space = field.find(' ');
    if (space == std::string_view::npos || space == 0 || space + 1 == field.size()) {
      reporter.Fail(message.offset, "a field 'type name' in format " + Quoted(text.substr(0, colon)),
                    Quoted(field));
    }
    const TypeSpec type = ParseTypeSpec(field.substr(0, space), max_array_length, message.offset, reporter);
    format.fields.push_back({.type_name = std::string(type.base),
                             .basic = BasicTypeNamed(type.base),
                             .array_length = type.array_length,
                             .name = std::string(field.substr(space + 1))});
  }
  if (format.fields.empty()) {
    reporter.Fail(message.offset, "at least one field in format " + Quoted(text.substr(0, colon)), "none");
  }
  return {std::string(text.substr(0, colon)), std::move(format)};
}

// ---------------------------------------------------------------------------------------------------
// A subscribed format flattened to leaf fields (nested types and arrays expanded, padding dropped)

struct LeafField {
  std::size_t offset = 0;  ///< in the D message's data
  BasicType type = BasicType::kUint8;
};

struct TopicLayout {
  std::vector<std::string> names;  ///< moved to TopicInfo::fields once built
  std::vector<LeafField> leaves;
  std::size_t full_bytes = 0;  ///< every field, trailing padding included
  std::size_t min_bytes = 0;   ///< without the trailing top-level padding a writer may leave out
  std::size_t timestamp_offset = 0;
};

/// Flattens one format for a subscription. Sizes and field counts are measured first (memoised, with
/// the cycle and depth checks), so nothing is allocated for a format the limits refuse.
class LayoutBuilder {
 public:
  LayoutBuilder(const std::unordered_map<std::string, Format>& formats, const ReadLimits& limits,
                const Reporter& reporter)
      : formats_(formats), limits_(limits), reporter_(reporter) {}

  TopicLayout Build(const std::string& name, std::uint64_t subscription_offset) {
    const auto it = formats_.find(name);
    if (it == formats_.end()) {
      reporter_.Fail(subscription_offset, "a format for the subscribed message", Quoted(name) + ", never defined");
    }
    std::vector<std::string> path;
    const Extent total = Measure(name, it->second, 0, path);
    TopicLayout layout;
    layout.full_bytes = static_cast<std::size_t>(total.bytes);
    layout.names.reserve(static_cast<std::size_t>(total.fields));
    layout.leaves.reserve(static_cast<std::size_t>(total.fields));
    std::size_t offset = 0;
    bool has_timestamp = false;
    for (const FormatField& field : it->second.fields) {
      if (field.name == "timestamp" && field.basic == BasicType::kUint64 && field.array_length == 1) {
        layout.timestamp_offset = offset;
        has_timestamp = true;
      }
      offset = FlattenField(field, "", offset, layout);
      // "If the padding field is the last field, then this field may not be logged": the data may
      // end where the last field that is not padding ends.
      if (!IsPadding(field.name)) layout.min_bytes = offset;
    }
    if (!has_timestamp) {
      reporter_.Fail(subscription_offset, "a 'uint64_t timestamp' field in subscribed format " + Quoted(name),
                     "none");
    }
    return layout;
  }

 private:
  struct Extent {
    std::uint64_t bytes = 0;
    std::uint64_t fields = 0;  ///< leaf fields after flattening, padding not counted
  };

  const Format& Lookup(const FormatField& field, const std::string& owner, const Format& owner_format) const {
    const auto it = formats_.find(field.type_name);
    if (it == formats_.end()) {
      reporter_.Fail(owner_format.offset,
                     "a basic type or a defined format for field " + Quoted(field.name) + " of format " + Quoted(owner),
                     Quoted(field.type_name));
    }
    return it->second;
  }

  Extent Measure(const std::string& name, const Format& format, int depth, std::vector<std::string>& path) {
    if (const auto done = measured_.find(name); done != measured_.end()) return done->second;
    if (std::find(path.begin(), path.end(), name) != path.end()) {
      reporter_.Fail(format.offset, "nested formats without a cycle", "the cycle " + Chain(path, name));
    }
    if (depth > limits_.max_nesting_depth) {
      reporter_.Fail(format.offset, "formats nested at most " + std::to_string(limits_.max_nesting_depth) + " deep",
                     "the chain " + Chain(path, name));
    }
    path.push_back(name);
    Extent extent;
    for (const FormatField& field : format.fields) {
      Extent element{.bytes = 0, .fields = 1};
      if (field.basic) {
        element.bytes = BasicTypeBytes(*field.basic);
      } else {
        element = Measure(field.type_name, Lookup(field, name, format), depth + 1, path);
      }
      extent.bytes = SaturatingMultiplyAdd(extent.bytes, element.bytes, field.array_length);
      if (!IsPadding(field.name)) {
        extent.fields = SaturatingMultiplyAdd(extent.fields, element.fields, field.array_length);
      }
      CheckLimits(name, format, extent);
    }
    path.pop_back();
    measured_.emplace(name, extent);
    return extent;
  }

  void CheckLimits(const std::string& name, const Format& format, const Extent& extent) const {
    if (extent.bytes > limits_.max_message_bytes) {
      reporter_.Fail(format.offset, "a format of at most " + std::to_string(limits_.max_message_bytes) + " bytes",
                     Quoted(name) + " of more");
    }
    if (extent.fields > limits_.max_fields_per_topic) {
      reporter_.Fail(format.offset,
                     "a format of at most " + std::to_string(limits_.max_fields_per_topic) + " fields (flattened)",
                     Quoted(name) + " of more");
    }
  }

  /// Appends the leaves of `field` at `offset` (names `prefix` + pyulog's `name[i]` / `name.sub`);
  /// returns the offset after it. Padding is skipped whole, nested or not.
  std::size_t FlattenField(const FormatField& field, const std::string& prefix, std::size_t offset,
                           TopicLayout& layout) const {
    const Format* nested = field.basic ? nullptr : &formats_.at(field.type_name);
    const std::size_t element_bytes =
        field.basic ? BasicTypeBytes(*field.basic) : static_cast<std::size_t>(measured_.at(field.type_name).bytes);
    const std::size_t length = static_cast<std::size_t>(field.array_length);
    if (IsPadding(field.name)) return offset + element_bytes * length;
    for (std::size_t i = 0; i < length; ++i) {
      std::string name = prefix + field.name;
      if (length > 1) name += "[" + std::to_string(i) + "]";
      const std::size_t element_offset = offset + i * element_bytes;
      if (nested) {
        std::size_t sub_offset = element_offset;
        for (const FormatField& sub : nested->fields) sub_offset = FlattenField(sub, name + ".", sub_offset, layout);
      } else {
        layout.names.push_back(std::move(name));
        layout.leaves.push_back({.offset = element_offset, .type = *field.basic});
      }
    }
    return offset + element_bytes * length;
  }

  static std::string Chain(const std::vector<std::string>& path, const std::string& last) {
    std::string chain;
    for (const std::string& name : path) chain += Quoted(name) + " -> ";
    return chain + Quoted(last);
  }

  const std::unordered_map<std::string, Format>& formats_;
  const ReadLimits& limits_;
  const Reporter& reporter_;
  std::map<std::string, Extent> measured_;
};

// ---------------------------------------------------------------------------------------------------
// Keys and values of 'I', 'M', 'P', 'Q' ("'I': Information Message": key is "type name")

struct TypedKey {
  std::string_view type;
  std::string_view name;
};

TypedKey SplitKey(std::string_view key, std::uint64_t offset, const Reporter& reporter) {
  const std::size_t space = key.find(' ');
  if (space == std::string_view::npos || space == 0 || space + 1 == key.size()) {
    reporter.Fail(offset, "a key 'type name'", Quoted(key));
  }
  return {key.substr(0, space), key.substr(space + 1)};
}

/// char[n] as text, a basic scalar as exact decimal text, anything else (arrays, nested) as hex.
std::string InfoValueText(const TypedKey& key, std::string_view value, std::uint64_t offset,
                          const Reporter& reporter) {
  const std::size_t open = key.type.find('[');
  const std::string_view base = key.type.substr(0, open);
  if (base == "char") return std::string(value);
  const std::optional<BasicType> basic = BasicTypeNamed(base);
  if (!basic || open != std::string_view::npos) return Hex(value);
  if (value.size() != BasicTypeBytes(*basic)) {
    reporter.Fail(offset, std::to_string(BasicTypeBytes(*basic)) + " value bytes for " + Quoted(key.type) + " " +
                              Quoted(key.name),
                  std::to_string(value.size()));
  }
  return FormatScalar(*basic, value.data());
}

struct ParameterValue {
  double value = 0.0;
  bool is_integer = false;
};

/// "'P': Parameter Message": "The data type is restricted to int32_t and float."
ParameterValue DecodeParameter(const TypedKey& key, std::string_view value, std::uint64_t offset,
                               const Reporter& reporter) {
  const bool is_integer = key.type == "int32_t";
  if (!is_integer && key.type != "float") {
    reporter.Fail(offset, "a parameter of type int32_t or float", Quoted(key.type) + " for " + Quoted(key.name));
  }
  if (value.size() != 4) {
    reporter.Fail(offset, "4 value bytes for parameter " + Quoted(key.name), std::to_string(value.size()));
  }
  const double decoded = is_integer ? static_cast<double>(LoadLittleEndian<std::int32_t>(value.data()))
                                    : static_cast<double>(LoadLittleEndian<float>(value.data()));
  return {decoded, is_integer};
}

/// "'L': Logged String Message": log_level '0' (EMERG) .. '7' (DEBUG).
int LogLevel(std::uint8_t level_char) {
  return level_char >= '0' && level_char <= '7' ? level_char - '0' : -1;
}

// ---------------------------------------------------------------------------------------------------
// The parser

using TopicKey = std::pair<std::string, int>;

struct TopicState {
  TopicInfo info;
  TopicLayout layout;
  std::uint64_t first_timestamp_us = 0, last_timestamp_us = 0;
};

/// Messages of one kind skipped, for one aggregated warning line.
struct SkipCount {
  std::uint64_t first_offset = 0;
  std::uint64_t count = 0;
};

/// D messages of a topic whose size does not fit its format (skipped, as pyulog skips them).
struct WrongSize {
  SkipCount skipped;
  std::size_t first_size = 0;
};

struct DefaultValues {
  std::optional<double> system;         ///< default_types bit 0
  std::optional<double> configuration;  ///< default_types bit 1
};

class UlogParser {
 public:
  UlogParser(std::istream& in, std::string_view file_name, const ReadLimits& limits,
             std::optional<TopicKey> selected)
      : input_(in), reporter_(file_name), limits_(limits), selected_key_(std::move(selected)),
        subscription_topic_(kMaxMsgIds, kNoTopic) {
    summary_.format = "ulog";
  }

  void Run() {
    if (!ReadFileHeader()) return;
    Message message;
    while (NextMessage(message)) {
      Dispatch(message);
      seen_message_ = true;
    }
  }

  LogSummary TakeSummary() {
    AddSkipWarnings();  // before the topic names move out
    for (const auto& [key, index] : topic_index_) summary_.topics.push_back(FinishedInfo(topics_[index]));
    summary_.parameters = FinishedParameters();
    summary_.end_time_s = static_cast<double>(latest_timestamp_us_) / kMicrosecondsPerSecond;
    return std::move(summary_);
  }

  Topic TakeTopic() {
    if (!selected_index_) {
      reporter_.Fail(input_.offset(),
                     "topic " + Quoted(selected_key_->first) + " instance " + std::to_string(selected_key_->second),
                     TopicList());
    }
    selected_.info = FinishedInfo(topics_[*selected_index_]);
    return std::move(selected_);
  }

 private:
  static constexpr std::int32_t kNoTopic = -1;

  // --- "Header Section"
  bool ReadFileHeader() {
    input_.Fill(kFileHeaderBytes);
    const std::string_view head(input_.data(), input_.available());
    if (head.empty()) reporter_.Fail(0, "the ULog file magic " + Hex(kMagic), "an empty input");
    const std::size_t compared = std::min(head.size(), kMagic.size());
    if (head.substr(0, compared) != kMagic.substr(0, compared)) {
      reporter_.Fail(0, "the ULog file magic " + Hex(kMagic), Hex(head.substr(0, kMagic.size())));
    }
    if (head.size() < kFileHeaderBytes) {
      MarkCut(0, "the 16-byte file header", head.size());
      return false;
    }
    summary_.version = static_cast<unsigned char>(head[7]);
    if (summary_.version > 1) {
      summary_.warnings.push_back(reporter_.Line(7, "file format version " + std::to_string(summary_.version) +
                                                        " is newer than 1; read as version 1"));
    }
    latest_timestamp_us_ = LoadLittleEndian<std::uint64_t>(head.data() + 8);
    summary_.start_time_s = static_cast<double>(latest_timestamp_us_) / kMicrosecondsPerSecond;
    input_.Consume(kFileHeaderBytes);
    return true;
  }

  void MarkCut(std::uint64_t offset, std::string_view expected, std::size_t found_bytes) {
    summary_.truncated_at_byte = offset;
    summary_.warnings.push_back(reporter_.Line(
        offset, "expected " + std::string(expected) + ", found only " + std::to_string(found_bytes) +
                    " bytes before the end of the file (file cut there; the partial message is dropped)"));
  }

  // --- Framing, with "appended_offsets": data appended at an offset cuts the message running over it.
  bool NextMessage(Message& message) {
    while (true) {
      const std::uint64_t offset = input_.offset();
      if (next_appended_ < appended_offsets_.size() && offset == appended_offsets_[next_appended_]) {
        ++next_appended_;
        continue;
      }
      if (!input_.Fill(kMessageHeaderBytes)) {
        if (input_.available() > 0) MarkCut(offset, "a 3-byte message header", input_.available());
        return false;
      }
      const std::size_t size = LoadLittleEndian<std::uint16_t>(input_.data());
      const std::size_t total = kMessageHeaderBytes + size;
      if (size > limits_.max_message_bytes) {
        reporter_.Fail(offset, "a message of at most " + std::to_string(limits_.max_message_bytes) + " bytes",
                       std::to_string(size));
      }
      if (next_appended_ < appended_offsets_.size() && offset + total > appended_offsets_[next_appended_]) {
        if (!SkipToAppendedData(offset, total)) return false;
        continue;
      }
      if (!input_.Fill(total)) {
        MarkCut(offset, "a message of " + std::to_string(total) + " bytes", input_.available());
        return false;
      }
      message = {.type = input_.data()[2], .offset = offset, .payload = std::string_view(input_.data() + 3, size)};
      input_.Consume(total);  // the payload stays valid until the next Fill
      return true;
    }
  }

  bool SkipToAppendedData(std::uint64_t offset, std::size_t total) {
    const std::uint64_t appended = appended_offsets_[next_appended_];
    if (!input_.Skip(appended - offset)) {
      MarkCut(offset, "a message of " + std::to_string(total) + " bytes",
              static_cast<std::size_t>(input_.offset() - offset));
      return false;
    }
    summary_.warnings.push_back(reporter_.Line(
        offset, "the message of " + std::to_string(total) + " bytes here is cut by the data appended at byte " +
                    std::to_string(appended) + " (dropped; reading goes on there)"));
    return true;
  }

  void Dispatch(const Message& message) {
    switch (message.type) {
      case 'B': OnFlagBits(message); break;
      case 'F': OnFormat(message); break;
      case 'I': OnInfo(message); break;
      case 'M': OnMultiInfo(message); break;
      case 'P': OnParameter(message); break;
      case 'Q': OnDefaultParameter(message); break;
      case 'A': in_data_section_ = true; OnSubscription(message); break;
      case 'R': OnUnsubscription(message); break;
      case 'D': OnData(message); break;
      case 'L': in_data_section_ = true; OnLogged(message); break;
      case 'C': in_data_section_ = true; OnTaggedLogged(message); break;
      case 'S': break;  // sync: for recovery after corruption, which this reader does not attempt
      case 'O': OnDropout(message); break;
      default: Count(unknown_types_[static_cast<unsigned char>(message.type)], message.offset); break;
    }
  }

  // --- "'B': Flag Bits Message"
  void OnFlagBits(const Message& message) {
    if (seen_message_) {
      summary_.warnings.push_back(
          reporter_.Line(message.offset, "the flag bits message should be the first message; read anyway"));
    }
    PayloadCursor cursor(message, reporter_);
    const std::string_view compat = cursor.Take(8, "compat_flags");
    const std::uint64_t incompat_offset = cursor.FieldOffset();
    const std::string_view incompat = cursor.Take(8, "incompat_flags");
    std::array<std::uint64_t, 3> offsets{};
    for (std::uint64_t& appended : offsets) appended = cursor.Read<std::uint64_t>("appended_offsets");
    // "If the msg_size is bigger than expected (currently 40), any additional bytes must be ignored."
    const bool unknown_incompat = (static_cast<std::uint8_t>(incompat[0]) & ~kIncompatDataAppended) != 0 ||
                                  incompat.substr(1).find_first_not_of('\0') != std::string_view::npos;
    if (unknown_incompat) {
      reporter_.Fail(incompat_offset,
                     "no incompatible flag other than DATA_APPENDED (bit 0 of incompat_flags[0]), which this "
                     "reader knows",
                     "incompat_flags " + Hex(incompat) + " (the log has changes this reader cannot parse)");
    }
    compat_flags0_ = static_cast<std::uint8_t>(compat[0]);
    if ((static_cast<std::uint8_t>(incompat[0]) & kIncompatDataAppended) != 0) {
      SetAppendedOffsets(offsets, incompat_offset + 8);
    } else if (offsets != std::array<std::uint64_t, 3>{}) {
      summary_.warnings.push_back(reporter_.Line(
          incompat_offset + 8, "appended_offsets set without the DATA_APPENDED flag; ignored"));
    }
  }

  void SetAppendedOffsets(const std::array<std::uint64_t, 3>& offsets, std::uint64_t field_offset) {
    std::uint64_t previous = input_.offset();
    for (const std::uint64_t appended : offsets) {
      if (appended == 0) break;  // "set the first appended_offsets that is currently 0"
      if (appended < previous) {
        reporter_.Fail(field_offset, "appended_offsets increasing and after the flag bits message (byte " +
                                         std::to_string(input_.offset()) + ")",
                       std::to_string(appended));
      }
      appended_offsets_.push_back(appended);
      previous = appended;
    }
  }

  // --- "'F': Format Message"
  void OnFormat(const Message& message) {
    auto [name, format] = ParseFormat(message, limits_.max_message_bytes, reporter_);
    formats_.insert_or_assign(std::move(name), std::move(format));
  }

  // --- "'I': Information Message", "'M': Multi Information Message"
  void OnInfo(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint8_t key_length = cursor.Read<std::uint8_t>("key_len");
    const std::uint64_t key_offset = cursor.FieldOffset();
    const TypedKey key = SplitKey(cursor.Take(key_length, "the key"), key_offset, reporter_);
    summary_.info.insert_or_assign(std::string(key.name), InfoValueText(key, cursor.Rest(), key_offset, reporter_));
  }

  void OnMultiInfo(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const bool is_continued = cursor.Read<std::uint8_t>("is_continued") != 0;
    const std::uint8_t key_length = cursor.Read<std::uint8_t>("key_len");
    const std::uint64_t key_offset = cursor.FieldOffset();
    const TypedKey key = SplitKey(cursor.Take(key_length, "the key"), key_offset, reporter_);
    const std::string value = InfoValueText(key, cursor.Rest(), key_offset, reporter_);
    const std::string name(key.name);
    if (multi_info_keys_.insert(name).second) {
      summary_.info.insert_or_assign(name, value);
    } else {
      summary_.info[name] += (is_continued ? "" : "\n") + value;
    }
  }

  // --- "'P': Parameter Message", "'Q': Default Parameter Message"
  void OnParameter(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint8_t key_length = cursor.Read<std::uint8_t>("key_len");
    const std::uint64_t key_offset = cursor.FieldOffset();
    const TypedKey key = SplitKey(cursor.Take(key_length, "the key"), key_offset, reporter_);
    const ParameterValue value = DecodeParameter(key, cursor.Rest(), key_offset, reporter_);
    std::string name(key.name);
    if (in_data_section_) {  // "used in the Data section when the parameter value changes"
      summary_.parameter_changes.push_back(
          {.time_s = static_cast<double>(latest_timestamp_us_) / kMicrosecondsPerSecond,
           .name = std::move(name), .value = value.value});
    } else {
      Parameter parameter{.name = name, .value = value.value, .default_value = {}, .is_integer = value.is_integer};
      parameters_.insert_or_assign(std::move(name), std::move(parameter));
    }
  }

  void OnDefaultParameter(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint8_t default_types = cursor.Read<std::uint8_t>("default_types");
    const std::uint8_t key_length = cursor.Read<std::uint8_t>("key_len");
    const std::uint64_t key_offset = cursor.FieldOffset();
    const TypedKey key = SplitKey(cursor.Take(key_length, "the key"), key_offset, reporter_);
    const ParameterValue value = DecodeParameter(key, cursor.Rest(), key_offset, reporter_);
    DefaultValues& defaults = defaults_[std::string(key.name)];
    if ((default_types & 0x01) != 0) defaults.system = value.value;
    if ((default_types & 0x02) != 0) defaults.configuration = value.value;
  }

  // --- "'A': Subscription Message", "'R': Unsubscription Message"
  void OnSubscription(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint8_t multi_id = cursor.Read<std::uint8_t>("multi_id");
    const std::uint16_t msg_id = cursor.Read<std::uint16_t>("msg_id");
    TopicKey key{std::string(cursor.Rest()), multi_id};
    auto [it, inserted] = topic_index_.try_emplace(key, topics_.size());
    if (inserted) AddTopic(key, message.offset);
    subscription_topic_[msg_id] = static_cast<std::int32_t>(it->second);
  }

  void AddTopic(const TopicKey& key, std::uint64_t offset) {
    TopicState topic;
    topic.layout = LayoutBuilder(formats_, limits_, reporter_).Build(key.first, offset);
    total_fields_ += topic.layout.leaves.size();
    if (total_fields_ > kMaxFieldsPerLog) {  // each topic is capped, their number is not otherwise
      reporter_.Fail(offset, "at most " + std::to_string(kMaxFieldsPerLog) + " fields over all topics",
                     "more at the subscription of " + Quoted(key.first));
    }
    topic.info.name = key.first;
    topic.info.instance = key.second;
    topic.info.fields = std::move(topic.layout.names);
    topic.info.units.assign(topic.info.fields.size(), std::string());
    if (selected_key_ && *selected_key_ == key) {
      selected_index_ = topics_.size();
      selected_.columns.resize(topic.info.fields.size());
    }
    topics_.push_back(std::move(topic));
  }

  void OnUnsubscription(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    subscription_topic_[cursor.Read<std::uint16_t>("msg_id")] = kNoTopic;
  }

  // --- "'D': Logged Data Message"
  void OnData(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint16_t msg_id = cursor.Read<std::uint16_t>("msg_id");
    const std::int32_t index = subscription_topic_[msg_id];
    if (index == kNoTopic) {
      Count(unsubscribed_[msg_id], message.offset);
      return;
    }
    TopicState& topic = topics_[static_cast<std::size_t>(index)];
    const std::string_view data = message.payload.substr(2);
    if (data.size() < topic.layout.min_bytes || data.size() > topic.layout.full_bytes) {
      WrongSize& wrong = wrong_sizes_[static_cast<std::size_t>(index)];
      if (wrong.skipped.count == 0) wrong.first_size = data.size();
      Count(wrong.skipped, message.offset);
      return;
    }
    const auto timestamp_us = LoadLittleEndian<std::uint64_t>(data.data() + topic.layout.timestamp_offset);
    if (topic.info.rows == 0) topic.first_timestamp_us = timestamp_us;
    topic.last_timestamp_us = timestamp_us;
    ++topic.info.rows;
    latest_timestamp_us_ = std::max(latest_timestamp_us_, timestamp_us);
    if (selected_index_ && *selected_index_ == static_cast<std::size_t>(index)) {
      AppendRow(topic.layout, data.data(), timestamp_us);
    }
  }


  void AppendRow(const TopicLayout& layout, const char* data, std::uint64_t timestamp_us) {
    for (std::size_t f = 0; f < layout.leaves.size(); ++f) {
      selected_.columns[f].push_back(DecodeBasic(layout.leaves[f].type, data + layout.leaves[f].offset));
    }
    selected_.time_s.push_back(static_cast<double>(timestamp_us) / kMicrosecondsPerSecond);
  }

  // --- "'L': Logged String Message", "'C': Tagged Logged String Message", "'O': Dropout message"
  void OnLogged(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint8_t level = cursor.Read<std::uint8_t>("log_level");
    const auto timestamp_us = cursor.Read<std::uint64_t>("timestamp");
    summary_.messages.push_back({.time_s = static_cast<double>(timestamp_us) / kMicrosecondsPerSecond,
                                 .level = LogLevel(level), .tag = std::nullopt, .text = std::string(cursor.Rest())});
  }

  void OnTaggedLogged(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint8_t level = cursor.Read<std::uint8_t>("log_level");
    const std::uint16_t tag = cursor.Read<std::uint16_t>("tag");
    const auto timestamp_us = cursor.Read<std::uint64_t>("timestamp");
    summary_.messages.push_back({.time_s = static_cast<double>(timestamp_us) / kMicrosecondsPerSecond,
                                 .level = LogLevel(level), .tag = tag, .text = std::string(cursor.Rest())});
  }

  void OnDropout(const Message& message) {
    PayloadCursor cursor(message, reporter_);
    const std::uint16_t duration_ms = cursor.Read<std::uint16_t>("duration");
    summary_.dropouts.push_back({.time_s = static_cast<double>(latest_timestamp_us_) / kMicrosecondsPerSecond,
                                 .duration_s = duration_ms * kSecondsPerMillisecond});
  }

  // --- Finishing
  static void Count(SkipCount& skipped, std::uint64_t offset) {
    if (skipped.count++ == 0) skipped.first_offset = offset;
  }

  void AddSkipWarnings() {
    for (const auto& [index, wrong] : wrong_sizes_) {
      const TopicState& topic = topics_[index];
      const std::string sizes = topic.layout.min_bytes == topic.layout.full_bytes
                                    ? std::to_string(topic.layout.full_bytes)
                                    : std::to_string(topic.layout.min_bytes) + ".." +
                                          std::to_string(topic.layout.full_bytes);
      summary_.warnings.push_back(reporter_.Line(
          wrong.skipped.first_offset,
          "expected " + sizes + " data bytes for " + Quoted(topic.info.name) + " instance " +
              std::to_string(topic.info.instance) + " (its format), found " + std::to_string(wrong.first_size) +
              " (" + std::to_string(wrong.skipped.count) + " such messages skipped)"));
    }
    for (const auto& [msg_id, skipped] : unsubscribed_) {
      summary_.warnings.push_back(reporter_.Line(
          skipped.first_offset, "expected a data message for a subscribed msg_id, found msg_id " +
                                    std::to_string(msg_id) + " (" + std::to_string(skipped.count) +
                                    " such messages skipped)"));
    }
    for (const auto& [type, skipped] : unknown_types_) {
      summary_.warnings.push_back(reporter_.Line(
          skipped.first_offset, "expected a known message type, found " +
                                    MessageTypeName(static_cast<char>(type)) + " (" +
                                    std::to_string(skipped.count) + " such messages skipped by their length)"));
    }
  }

  static TopicInfo FinishedInfo(TopicState& topic) {
    TopicInfo info = std::move(topic.info);
    if (info.rows > 0) {
      info.first_time_s = static_cast<double>(topic.first_timestamp_us) / kMicrosecondsPerSecond;
      info.last_time_s = static_cast<double>(topic.last_timestamp_us) / kMicrosecondsPerSecond;
    }
    return info;
  }

  std::vector<Parameter> FinishedParameters() {
    const bool log_has_defaults = (compat_flags0_ & kCompatDefaultParameters) != 0;
    std::vector<Parameter> parameters;
    parameters.reserve(parameters_.size());
    for (auto& [name, parameter] : parameters_) {
      const auto defaults = defaults_.find(name);
      if (defaults != defaults_.end()) {
        parameter.default_value = defaults->second.configuration ? defaults->second.configuration
                                                                 : defaults->second.system;
      }
      // "A log may not contain default values for all parameters. In those cases the default is
      // equal to the parameter value."
      if (!parameter.default_value && log_has_defaults) parameter.default_value = parameter.value;
      parameters.push_back(std::move(parameter));
    }
    return parameters;
  }

  std::string TopicList() const {
    if (topic_index_.empty()) return "no subscribed topic in the log";
    std::string list = "only these topics (instances):";
    std::string_view previous;
    for (const auto& [key, index] : topic_index_) {
      if (key.first != previous) {
        list += (previous.empty() ? " " : "), ") + Quoted(key.first) + " (" + std::to_string(key.second);
      } else {
        list += ", " + std::to_string(key.second);
      }
      previous = key.first;
    }
    return list + ")";
  }

  ChunkedInput input_;
  Reporter reporter_;
  ReadLimits limits_;
  std::optional<TopicKey> selected_key_;

  LogSummary summary_;
  Topic selected_;
  std::optional<std::size_t> selected_index_;

  std::unordered_map<std::string, Format> formats_;
  std::map<TopicKey, std::size_t> topic_index_;  // sorted by name, then instance
  std::vector<TopicState> topics_;
  std::vector<std::int32_t> subscription_topic_;  // msg_id -> index in topics_

  std::map<std::string, Parameter> parameters_;  // sorted by name
  std::map<std::string, DefaultValues> defaults_;
  std::set<std::string> multi_info_keys_;
  std::map<std::uint16_t, SkipCount> unsubscribed_;
  std::map<std::size_t, WrongSize> wrong_sizes_;  // by index in topics_
  std::map<unsigned char, SkipCount> unknown_types_;

  std::vector<std::uint64_t> appended_offsets_;
  std::size_t next_appended_ = 0;
  std::uint64_t latest_timestamp_us_ = 0;
  std::size_t total_fields_ = 0;
  std::uint8_t compat_flags0_ = 0;
  bool in_data_section_ = false;  // "This section ends before the start of the first Subscription
                                  // Message or Logging message, whichever comes first."
  bool seen_message_ = false;
};

}  // namespace

bool LooksLikeUlog(std::string_view first_bytes) { return first_bytes.starts_with(kMagic); }

LogSummary ReadUlogSummary(std::istream& in, std::string_view file_name, const ReadLimits& limits) {
  UlogParser parser(in, file_name, limits, std::nullopt);
  parser.Run();
  return parser.TakeSummary();
}

Topic ReadUlogTopic(std::istream& in, std::string_view file_name, std::string_view topic, int instance,
                    const ReadLimits& limits) {
  UlogParser parser(in, file_name, limits, TopicKey{std::string(topic), instance});
  parser.Run();
  return parser.TakeTopic();
}

}  // namespace quadtune::logs
