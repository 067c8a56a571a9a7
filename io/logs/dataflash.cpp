// ArduPilot DataFlash reader. References: ardupilot.org dev docs "Onboard Log format";
// libraries/AP_Logger/LogStructure.h ("Format characters in the format string for binary log
// messages", log_Units, log_Multipliers and the comment above it); pymavlink DFReader.py (DFFormat,
// DFMessage.__getattr__, DFReader_binary._parse_next), whose behaviour this reader matches where the
// format leaves a choice.
//
// Multipliers (FMTU MultIds → MULT), the choice made here:
//   * pymavlink never scales a value by its FMTU multiplier: values stay raw and DFFormat.set_mult_ids
//     only prefixes the unit ("cm/s" for raw cm/s under unit m/s and multiplier 1e-2). This reader
//     multiplies the value instead and keeps the unit as UNIT names it: the same quantity, in base
//     units (LogStructure.h: "this multiplier information applies to the raw value present in the log").
//   * Multiplier ids '-' (0, "no multiplier e.g. a string") and '?' (1, "not worked out yet") and
//     any multiplier of 0 or 1 leave the value alone; pymavlink's MULT_TO_PREFIX maps 0 and 1 to no prefix.
//   * c C e E (×0.01) and L (×1e-7): the scale comes from the format character, as pymavlink applies it
//     (FORMAT_TO_STRUCT), and the FMTU multiplier of such a column is ignored for the value and for the
//     unit (set_mult_ids skips columns whose format has its own multiplier). LogStructure.h says the
//     opposite (the FMTU multiplier applies to the raw integer, the format's "centi" is to be ignored);
//     the two agree wherever FMTU gives 1e-2 for c/C/e/E and 1e-7 for L, which is almost everywhere.
//     Where they differ, e.g. XKF3 IMX (format c, unit Gauss, multiplier 1e-3: raw milligauss), this
//     reader gives what mavlogdump gives (raw / 100), so figures can be checked against it.
//   * MULT values are logged as float widened to double (0.01 is 0.009999999776...); they are rounded
//     to 7 significant digits as pymavlink does, and a multiplier below 1 is applied as a division by
//     its (integral) reciprocal, as pymavlink divides by 100 and 1e7, so raw / 100 is correctly rounded.
#include "io/logs/dataflash.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace quadtune::logs {
namespace {

static_assert(std::endian::native == std::endian::little, "DataFlash is little-endian; decoding uses memcpy");

constexpr std::uint8_t kHeader1 = 0xA3;
constexpr std::uint8_t kHeader2 = 0x95;
constexpr std::uint8_t kFmtType = 0x80;
constexpr std::size_t kHeaderBytes = 3;
constexpr std::size_t kFmtLength = 89;  // header, Type B, Length B, Name n, Format N, Columns Z
constexpr std::size_t kReadBlockBytes = std::size_t{1} << 20;
constexpr std::size_t kArrayElements = 32;  // format `a`: int16_t[32]
constexpr std::size_t kMaxInstancesPerType = 1024;
constexpr std::size_t kMaxHeldBackBytes = std::size_t{16} << 20;  // rows waiting for their type's FMTU

// ---------------------------------------------------------------------------------------------------
// Format characters (LogStructure.h)

enum class FieldType : std::uint8_t {
  kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64,
  kFloat16, kFloat32, kFloat64, kText, kInt16Array
};

struct FormatChar {
  FieldType type;
  std::uint8_t size_bytes;
  double divisor;  ///< the value is raw / divisor for c C e E L; 0 where the character implies no scale
};

std::optional<FormatChar> DescribeFormatChar(char c) {
  switch (c) {
    case 'b': return FormatChar{FieldType::kInt8, 1, 0.0};
    case 'B': return FormatChar{FieldType::kUint8, 1, 0.0};
    case 'M': return FormatChar{FieldType::kUint8, 1, 0.0};  // flight mode (pymavlink reads it signed; modes < 128)
    case 'h': return FormatChar{FieldType::kInt16, 2, 0.0};
    case 'H': return FormatChar{FieldType::kUint16, 2, 0.0};
    case 'i': return FormatChar{FieldType::kInt32, 4, 0.0};
    case 'I': return FormatChar{FieldType::kUint32, 4, 0.0};
    case 'q': return FormatChar{FieldType::kInt64, 8, 0.0};
    case 'Q': return FormatChar{FieldType::kUint64, 8, 0.0};
    case 'f': return FormatChar{FieldType::kFloat32, 4, 0.0};
    case 'd': return FormatChar{FieldType::kFloat64, 8, 0.0};
    case 'g': return FormatChar{FieldType::kFloat16, 2, 0.0};  // half float: pymavlink's FORMAT_TO_STRUCT has it
    case 'n': return FormatChar{FieldType::kText, 4, 0.0};
    case 'N': return FormatChar{FieldType::kText, 16, 0.0};
    case 'Z': return FormatChar{FieldType::kText, 64, 0.0};
    case 'c': return FormatChar{FieldType::kInt16, 2, 100.0};
    case 'C': return FormatChar{FieldType::kUint16, 2, 100.0};
    case 'e': return FormatChar{FieldType::kInt32, 4, 100.0};
    case 'E': return FormatChar{FieldType::kUint32, 4, 100.0};
    case 'L': return FormatChar{FieldType::kInt32, 4, 1e7};  // latitude/longitude, degrees × 1e7
    case 'a': return FormatChar{FieldType::kInt16Array, 2 * kArrayElements, 0.0};
    default: return std::nullopt;
  }
}

bool IsNumeric(FieldType t) { return t != FieldType::kText && t != FieldType::kInt16Array; }
bool IsInteger(FieldType t) { return IsNumeric(t) && t != FieldType::kFloat16 && t != FieldType::kFloat32 && t != FieldType::kFloat64; }

// ---------------------------------------------------------------------------------------------------
// Decoding bytes

template <class T>
T Load(const std::uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof value);
  return value;
}

double HalfToDouble(std::uint16_t bits) {
  const int exponent = (bits >> 10) & 0x1f;
  const int mantissa = bits & 0x3ff;
  double magnitude;
  if (exponent == 0) {
    magnitude = std::ldexp(mantissa, -24);
  } else if (exponent == 31) {
    magnitude = mantissa == 0 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  } else {
    magnitude = std::ldexp(mantissa + 1024, exponent - 25);
  }
  return (bits & 0x8000) != 0 ? -magnitude : magnitude;
}

double ReadNumber(const std::uint8_t* p, FieldType type) {
  switch (type) {
    case FieldType::kInt8: return static_cast<double>(static_cast<std::int8_t>(p[0]));
    case FieldType::kUint8: return static_cast<double>(p[0]);
    case FieldType::kInt16: return static_cast<double>(Load<std::int16_t>(p));
    case FieldType::kUint16: return static_cast<double>(Load<std::uint16_t>(p));
    case FieldType::kInt32: return static_cast<double>(Load<std::int32_t>(p));
    case FieldType::kUint32: return static_cast<double>(Load<std::uint32_t>(p));
    case FieldType::kInt64: return static_cast<double>(Load<std::int64_t>(p));
    case FieldType::kUint64: return static_cast<double>(Load<std::uint64_t>(p));
    case FieldType::kFloat16: return HalfToDouble(Load<std::uint16_t>(p));
    case FieldType::kFloat32: return static_cast<double>(Load<float>(p));
    case FieldType::kFloat64: return Load<double>(p);
    case FieldType::kText:
    case FieldType::kInt16Array: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// An integer column read exactly; a float column when finite and within int64 (truncated); else nothing.
std::optional<std::int64_t> ReadInteger(const std::uint8_t* p, FieldType type) {
  switch (type) {
    case FieldType::kInt64: return Load<std::int64_t>(p);
    case FieldType::kUint64: {
      const std::uint64_t v = Load<std::uint64_t>(p);
      if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return std::nullopt;
      return static_cast<std::int64_t>(v);
    }
    case FieldType::kText:
    case FieldType::kInt16Array: return std::nullopt;
    default: break;
  }
  const double v = ReadNumber(p, type);
  if (!(v > -9.2e18 && v < 9.2e18)) return std::nullopt;  // NaN fails too
  return static_cast<std::int64_t>(v);
}

/// A char[N] column up to its first NUL (ArduPilot fills the rest with NULs; a full one has none).
std::string_view ReadText(const std::uint8_t* p, std::size_t size_bytes) {
  const auto* begin = reinterpret_cast<const char*>(p);
  const void* nul = std::memchr(begin, 0, size_bytes);
  return {begin, nul != nullptr ? static_cast<std::size_t>(static_cast<const char*>(nul) - begin) : size_bytes};
}

/// Bytes of the file shown in a one-line message: printable ASCII as is, the rest as \xNN.
std::string Printable(std::string_view bytes) {
  std::string out;
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", u);
      out += hex;
    }
  }
  return out;
}

std::string HexBytes(const std::uint8_t* p, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "%s0x%02X", i == 0 ? "" : " ", p[i]);
    out += hex;
  }
  return out;
}

std::string At(std::string_view file_name, std::uint64_t offset) {
  return std::string(file_name) + ": byte " + std::to_string(offset) + ": ";
}

[[noreturn]] void Fail(std::string_view file_name, std::uint64_t offset, const std::string& what) {
  throw LogFormatError(At(file_name, offset) + what);
}

/// LogStructure.h log_Multipliers, whose ids "never change": in use before the log's MULT messages,
/// which ArduPilot writes after FMTUs that already name them (and which then say the same).
constexpr std::pair<char, double> kArduPilotMultipliers[] = {
    {'-', 0.0}, {'?', 1.0}, {'2', 1e2},  {'1', 1e1},  {'0', 1e0},  {'A', 1e-1}, {'B', 1e-2}, {'C', 1e-3},
    {'D', 1e-4}, {'E', 1e-5}, {'F', 1e-6}, {'G', 1e-7}, {'I', 1e-9}, {'!', 3.6},  {'/', 3600.0}};

/// MULT values are float widened to double; 7 significant digits give back the constant (pymavlink).
double RoundToFloatDigits(double multiplier) {
  char text[32];
  std::snprintf(text, sizeof text, "%.7g", multiplier);
  return std::strtod(text, nullptr);
}

// ---------------------------------------------------------------------------------------------------
// Message formats (FMT) and their decoding plans (FMTU, MULT)

/// What a message type means to the reader beyond its columns, from its name.
enum class Role : std::uint8_t { kData, kFmt, kFmtu, kUnit, kMult, kParm, kMsg, kVer };

bool IsHeaderRole(Role r) {  // FMT/FMTU/UNIT/MULT/PARM: the self-description and parameter dump
  return r == Role::kFmt || r == Role::kFmtu || r == Role::kUnit || r == Role::kMult || r == Role::kParm;
}

struct Column {
  std::string label;
  FieldType type = FieldType::kUint8;
  std::uint16_t offset = 0;  ///< from the start of the message (header included)
  std::uint8_t size_bytes = 0;
  double divisor = 0.0;      ///< of its format character
};

struct MessageFormat {
  bool defined = false;
  std::uint8_t type = 0;
  std::size_t length = 0;  ///< header included
  std::string name, format_chars, labels_text;
  std::vector<Column> columns;
  std::vector<std::string> field_names;  ///< numeric columns, `a` flattened
  std::vector<int> field_columns;        ///< the column of each field
  std::vector<std::uint8_t> field_elements;  ///< the element of an `a` column, 0 otherwise
  int time_us_column = -1;
  Role role = Role::kData;
  std::array<int, 3> role_columns{-1, -1, -1};  ///< FMTU: FmtType UnitIds MultIds; UNIT: Id Label;
                                                ///< MULT: Id Mult; PARM: Name Value Default; MSG: Message
  std::uint64_t defined_at_byte = 0;
};

int FindColumn(const MessageFormat& f, std::string_view label, bool want_text) {
  for (std::size_t i = 0; i < f.columns.size(); ++i) {
    if (f.columns[i].label != label) continue;
    const bool is_text = f.columns[i].type == FieldType::kText;
    return (is_text == want_text && f.columns[i].type != FieldType::kInt16Array) ? static_cast<int>(i) : -1;
  }
  return -1;
}

/// Which special message this is, and where its columns are; a special name whose columns are not
/// where the reader needs them stays an ordinary data message.
void AssignRole(MessageFormat& f) {
  f.role = Role::kData;
  f.role_columns = {-1, -1, -1};
  auto assign = [&](Role role, int first, int second, int third, bool third_required) {
    if (first < 0 || second < 0 || (third_required && third < 0)) return;
    f.role = role;
    f.role_columns = {first, second, third};
  };
  if (f.type == kFmtType) {
    f.role = Role::kFmt;
  } else if (f.name == "FMTU") {
    assign(Role::kFmtu, FindColumn(f, "FmtType", false), FindColumn(f, "UnitIds", true), FindColumn(f, "MultIds", true), true);
  } else if (f.name == "UNIT") {
    assign(Role::kUnit, FindColumn(f, "Id", false), FindColumn(f, "Label", true), -1, false);
  } else if (f.name == "MULT") {
    assign(Role::kMult, FindColumn(f, "Id", false), FindColumn(f, "Mult", false), -1, false);
  } else if (f.name == "PARM") {  // Default: newer logs only
    assign(Role::kParm, FindColumn(f, "Name", true), FindColumn(f, "Value", false), FindColumn(f, "Default", false), false);
  } else if (f.name == "MSG") {
    const int message = FindColumn(f, "Message", true);
    assign(Role::kMsg, message, message, -1, false);
  } else if (f.name == "VER") {
    f.role = Role::kVer;
  }
}

enum class Scale : std::uint8_t { kNone, kMultiply, kDivide };

struct FieldDecoder {
  std::uint16_t offset = 0;
  FieldType type = FieldType::kUint8;
  Scale scale = Scale::kNone;
  double factor = 1.0;

  double Decode(const std::uint8_t* message) const {
    const double raw = ReadNumber(message + offset, type);
    switch (scale) {
      case Scale::kNone: return raw;
      case Scale::kMultiply: return raw * factor;
      case Scale::kDivide: return raw / factor;
    }
    return raw;
  }
};

/// How to turn a message of one type into its fields: depends on FMTU and MULT, rebuilt when they change.
struct DecodePlan {
  std::vector<FieldDecoder> fields;
  int instance_column = -1;
  std::uint64_t built_for_units = 0, built_for_multipliers = 0;
  bool built = false;
};

/// FMTU of one type: one unit id and one multiplier id per column.
struct FormatUnits {
  std::string unit_ids, mult_ids;
  std::uint64_t generation = 0;
};

std::vector<std::string_view> SplitLabels(std::string_view text) {
  std::vector<std::string_view> labels;
  if (text.empty()) return labels;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    labels.push_back(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return labels;
    start = comma + 1;
  }
}

// ---------------------------------------------------------------------------------------------------
// The message stream: blocks from the istream, resynchronisation, formats, units, time.

class DataflashStream {
 public:
  DataflashStream(std::istream& in, std::string_view file_name, const ReadLimits& limits)
      : in_(in), file_name_(file_name), limits_(limits), buffer_(new std::uint8_t[kReadBlockBytes]) {
    DefineBuiltinFmt();
    for (const auto& [id, value] : kArduPilotMultipliers) multipliers_[static_cast<unsigned char>(id)] = value;
  }

  /// Calls visitor.OnMessage(format, message, offset) for every complete message of a defined type, in
  /// file order, once the stream has taken what it needs from it (FMT, FMTU, UNIT, MULT, time); and
  /// visitor.OnRow(format, message, offset, time_s, instance) for those of the types where
  /// visitor.WantsRows(format). A type's rows wait for its FMTU, which says which column is the
  /// instance and which multipliers apply: ArduPilot writes the FMTU of some types (IMU) after their
  /// first messages, and pymavlink applies it to the whole log (it indexes the file first).
  template <class Visitor>
  void Run(Visitor& visitor) {
    CheckStart();
    for (;;) {
      if (Available() < kHeaderBytes && !Fill(kHeaderBytes)) {
        FinishTail();
        ReleaseAllHeldBack(visitor);
        return;
      }
      const std::uint8_t* p = buffer_.get() + pos_;
      const bool header = p[0] == kHeader1 && p[1] == kHeader2;
      if (!header || !formats_[p[2]].defined) {
        Skip(p);
        continue;
      }
      const MessageFormat& format = formats_[p[2]];
      if (Available() < format.length && !Fill(format.length)) {
        EndSkipRun();
        MarkTruncated(format.name, format.length);
        ReleaseAllHeldBack(visitor);
        return;
      }
      p = buffer_.get() + pos_;
      EndSkipRun();
      const std::uint64_t offset = Offset();
      const std::optional<std::uint8_t> described = TakeMessage(format, p, offset);
      visitor.OnMessage(format, p, offset);
      if (visitor.WantsRows(format)) {
        if (rows_released_[format.type]) {
          visitor.OnRow(format, p, offset, time_s_, InstanceOf(format, p, offset));
        } else {
          HoldBack(format, p, offset, visitor);
        }
      }
      if (described) Release(*described, visitor);
      pos_ += format.length;
    }
  }

  double time_s() const { return time_s_; }  ///< of the message being visited
  bool message_has_time() const { return message_has_time_; }

  /// The instance of a message: its '#' column, 0 for a type without one.
  int InstanceOf(const MessageFormat& format, const std::uint8_t* message, std::uint64_t offset) {
    const DecodePlan& plan = PlanFor(format);
    if (plan.instance_column < 0) return 0;
    const Column& c = format.columns[static_cast<std::size_t>(plan.instance_column)];
    const std::optional<std::int64_t> v = ReadInteger(message + c.offset, c.type);
    if (!v || *v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
      Fail(file_name_, offset, "expected an instance number in column " + Printable(c.label) + " of " + Printable(format.name) +
                                   ", found " + std::to_string(ReadNumber(message + c.offset, c.type)));
    }
    return static_cast<int>(*v);
  }

  const DecodePlan& PlanFor(const MessageFormat& format) {
    DecodePlan& plan = plans_[format.type];
    const FormatUnits& units = units_[format.type];
    if (!plan.built || plan.built_for_units != units.generation || plan.built_for_multipliers != multiplier_generation_) {
      BuildPlan(format, units, plan);
    }
    return plan;
  }

  /// The unit of each field of a type, as UNIT names its FMTU unit id ("" where the log gives none).
  std::vector<std::string> UnitsFor(const MessageFormat& format) const {
    const std::string& unit_ids = units_[format.type].unit_ids;
    std::vector<std::string> units;
    units.reserve(format.field_columns.size());
    for (const int column : format.field_columns) {
      const auto c = static_cast<std::size_t>(column);
      units.push_back(c < unit_ids.size() ? unit_names_[static_cast<unsigned char>(unit_ids[c])] : std::string());
    }
    return units;
  }

  const MessageFormat& format(std::uint8_t type) const { return formats_[type]; }
  std::optional<std::uint64_t> truncated_at_byte() const { return truncated_at_byte_; }
  std::uint64_t bytes_seen() const { return base_offset_ + end_; }

  std::vector<std::string> Warnings() const {
    std::vector<std::string> warnings;
    if (garbage_runs_ > 0) {
      warnings.push_back(At(file_name_, first_garbage_at_) + "skipped " + std::to_string(garbage_bytes_) + " bytes in " +
                         std::to_string(garbage_runs_) +
                         " run(s) that do not start a message, resynchronising on the 0xA3 0x95 header (the first run starts " +
                         first_garbage_bytes_ + ")");
    }
    if (unknown_type_messages_ > 0) {
      warnings.push_back(At(file_name_, first_unknown_type_at_) + "expected a message of a type defined by a FMT, found type " +
                         std::to_string(first_unknown_type_) + " with none; skipped " +
                         std::to_string(unknown_type_bytes_) + " bytes from " + std::to_string(unknown_type_messages_) +
                         " such message(s) to the next header");
    }
    if (held_back_overflow_at_) {
      warnings.push_back(At(file_name_, *held_back_overflow_at_) + "expected FMTU messages for the types logged so far, found " +
                         std::to_string(kMaxHeldBackBytes >> 20) +
                         " MiB of their messages without; those and later ones have no instance column or FMTU multipliers");
    }
    if (truncated_warning_) warnings.push_back(*truncated_warning_);
    return warnings;
  }

 private:
  std::size_t Available() const { return end_ - pos_; }
  std::uint64_t Offset() const { return base_offset_ + pos_; }

  /// Makes at least `wanted` bytes available from pos_ (reading blocks); false at the end of the file.
  bool Fill(std::size_t wanted) {
    if (Available() >= wanted) return true;
    if (pos_ > 0) {
      std::memmove(buffer_.get(), buffer_.get() + pos_, Available());
      base_offset_ += pos_;
      end_ -= pos_;
      pos_ = 0;
    }
    while (end_ < wanted && !eof_) {
      in_.read(reinterpret_cast<char*>(buffer_.get() + end_), static_cast<std::streamsize>(kReadBlockBytes - end_));
      const auto got = static_cast<std::size_t>(in_.gcount());
      end_ += got;
      if (got == 0 || in_.bad()) {
        eof_ = true;
      } else if (!in_) {
        in_.clear();  // a short read sets eof and fail; the next read says whether it really was the end
      }
    }
    return Available() >= wanted;
  }

  /// A DataFlash log starts with the FMT that describes FMT (ArduPilot writes it first).
  void CheckStart() {
    Fill(kHeaderBytes);
    const std::uint8_t expected[kHeaderBytes] = {kHeader1, kHeader2, kFmtType};
    const std::size_t n = Available();
    if (n == 0) Fail(file_name_, 0, "expected a DataFlash log (0xA3 0x95 0x80, a FMT message), found an empty file");
    if (std::memcmp(buffer_.get(), expected, std::min(n, kHeaderBytes)) != 0) {
      Fail(file_name_, 0, "expected a DataFlash log (0xA3 0x95 0x80, a FMT message), found " +
                              HexBytes(buffer_.get(), std::min(n, kHeaderBytes)));
    }
  }

  /// Passes over bytes that do not start a message of a defined type, up to the next 0xA3.
  void Skip(const std::uint8_t* p) {
    if (!in_skip_run_) StartSkipRun(p);
    const std::uint8_t* from = p + 1;
    const std::uint8_t* end = buffer_.get() + end_;
    const void* next = std::memchr(from, kHeader1, static_cast<std::size_t>(end - from));
    const std::size_t next_pos = next != nullptr ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(next) - buffer_.get()) : end_;
    skip_run_bytes_ += next_pos - pos_;
    pos_ = next_pos;
  }

  void StartSkipRun(const std::uint8_t* p) {
    in_skip_run_ = true;
    skip_run_bytes_ = 0;
    skip_run_unknown_type_ = p[0] == kHeader1 && p[1] == kHeader2;  // a header whose type has no FMT
    if (skip_run_unknown_type_) {
      if (unknown_type_messages_++ == 0) {
        first_unknown_type_at_ = Offset();
        first_unknown_type_ = p[2];
      }
    } else if (garbage_runs_++ == 0) {
      first_garbage_at_ = Offset();
      first_garbage_bytes_ = "with " + HexBytes(p, std::min<std::size_t>(Available(), 4));
    }
  }

  void EndSkipRun() {
    if (!in_skip_run_) return;
    (skip_run_unknown_type_ ? unknown_type_bytes_ : garbage_bytes_) += skip_run_bytes_;
    in_skip_run_ = false;
  }

  /// Fewer than 3 bytes left: the start of a header is a cut message, anything else skipped bytes.
  void FinishTail() {
    const std::size_t n = Available();
    const std::uint8_t* p = buffer_.get() + pos_;
    const bool header_start = n > 0 && p[0] == kHeader1 && (n < 2 || p[1] == kHeader2);
    if (header_start) {
      EndSkipRun();
      MarkTruncated({}, 0);
      return;
    }
    if (n > 0) {
      if (!in_skip_run_) {
        in_skip_run_ = true;
        skip_run_unknown_type_ = false;
        skip_run_bytes_ = 0;
        if (garbage_runs_++ == 0) {
          first_garbage_at_ = Offset();
          first_garbage_bytes_ = "with " + HexBytes(p, n);
        }
      }
      skip_run_bytes_ += n;
      pos_ = end_;
    }
    EndSkipRun();
  }

  void MarkTruncated(std::string_view type_name, std::size_t length) {
    truncated_at_byte_ = Offset();
    const std::string inside = type_name.empty()
                                   ? "a message header (" + std::to_string(Available()) + " of 3 bytes)"
                                   : "a " + Printable(type_name) + " message (" + std::to_string(Available()) + " of " +
                                         std::to_string(length) + " bytes)";
    truncated_warning_ = At(file_name_, Offset()) + "the log ends inside " + inside +
                         "; every complete message before it was read (truncated at byte " +
                         std::to_string(Offset()) + ")";
  }

  /// What the stream itself needs from a message: its time, and the self-description. Returns the
  /// type an FMTU describes.
  std::optional<std::uint8_t> TakeMessage(const MessageFormat& format, const std::uint8_t* p, std::uint64_t offset) {
    message_has_time_ = format.time_us_column >= 0;
    if (message_has_time_) {
      const Column& c = format.columns[static_cast<std::size_t>(format.time_us_column)];
      time_s_ = ReadNumber(p + c.offset, c.type) / 1e6;
    }
    switch (format.role) {
      case Role::kFmt: TakeFmt(p, offset); break;
      case Role::kFmtu: return TakeFmtu(format, p);
      case Role::kUnit: TakeUnit(format, p); break;
      case Role::kMult: TakeMult(format, p); break;
      default: break;
    }
    return std::nullopt;
  }

  /// Keeps a row of a type whose FMTU has not come yet (or, past the cap, releases every type).
  template <class Visitor>
  void HoldBack(const MessageFormat& format, const std::uint8_t* p, std::uint64_t offset, Visitor& visitor) {
    const std::size_t cost = format.length + sizeof(HeldBackRow);
    if (held_back_bytes_ + cost > kMaxHeldBackBytes) {
      if (!held_back_overflow_at_) held_back_overflow_at_ = offset;
      ReleaseAllHeldBack(visitor);
      visitor.OnRow(format, p, offset, time_s_, InstanceOf(format, p, offset));
      return;
    }
    HeldBack& held = held_back_[format.type];
    held.bytes.insert(held.bytes.end(), p, p + format.length);
    held.rows.push_back(HeldBackRow{offset, time_s_});
    held_back_bytes_ += cost;
  }

  /// From now on rows of `type` go straight to the visitor; the ones held back go first.
  template <class Visitor>
  void Release(std::uint8_t type, Visitor& visitor) {
    rows_released_[type] = true;
    HeldBack& held = held_back_[type];
    if (held.rows.empty()) return;
    const MessageFormat& format = formats_[type];
    for (std::size_t i = 0; i < held.rows.size(); ++i) {
      const std::uint8_t* message = held.bytes.data() + i * format.length;
      visitor.OnRow(format, message, held.rows[i].offset, held.rows[i].time_s, InstanceOf(format, message, held.rows[i].offset));
    }
    held_back_bytes_ -= held.bytes.size() + held.rows.size() * sizeof(HeldBackRow);
    held = HeldBack{};
  }

  template <class Visitor>
  void ReleaseAllHeldBack(Visitor& visitor) {
    for (std::size_t type = 0; type < held_back_.size(); ++type) Release(static_cast<std::uint8_t>(type), visitor);
  }

  /// FMT is known before the first message: it is what reads the others (pymavlink does the same).
  void DefineBuiltinFmt() {
    formats_[kFmtType] = ParseFormat(kFmtType, kFmtLength, "FMT", "BBnNZ", "Type,Length,Name,Format,Columns", 0);
    type_of_name_.emplace("FMT", kFmtType);
  }

  /// A FMT message (LogStructure.h struct log_Format): checked, then defines (or repeats) a type.
  void TakeFmt(const std::uint8_t* p, std::uint64_t offset) {
    const std::uint8_t type = p[3];
    const std::size_t length = p[4];
    const std::string_view name = ReadText(p + 5, 4);
    const std::string_view format_chars = ReadText(p + 9, 16);
    const std::string_view labels = ReadText(p + 25, 64);
    MessageFormat& existing = formats_[type];
    if (existing.defined && existing.length == length && existing.name == name && existing.format_chars == format_chars &&
        existing.labels_text == labels) {
      return;  // ArduPilot repeats FMTs (and FMTU) for types defined while flying
    }
    MessageFormat f = ParseFormat(type, length, name, format_chars, labels, offset);
    if (existing.defined) {
      Fail(file_name_, offset, "expected type " + std::to_string(type) + " to keep its FMT of byte " +
                                   std::to_string(existing.defined_at_byte) + " (" + Printable(existing.name) + ", " +
                                   Printable(existing.format_chars) + ", length " + std::to_string(existing.length) +
                                   "), found " + Printable(name) + ", " + Printable(format_chars) + ", length " +
                                   std::to_string(length));
    }
    const auto [named, is_new_name] = type_of_name_.try_emplace(f.name, type);
    if (!is_new_name) {
      Fail(file_name_, offset, "expected a new name for type " + std::to_string(type) + ", found " + Printable(name) +
                                   ", the name of type " + std::to_string(named->second));
    }
    existing = std::move(f);
  }

  MessageFormat ParseFormat(std::uint8_t type, std::size_t length, std::string_view name, std::string_view format_chars,
                            std::string_view labels_text, std::uint64_t offset) const {
    const auto what = [&] { return "FMT of type " + std::to_string(type) + " (" + Printable(name) + ")"; };
    if (length < kHeaderBytes) {
      Fail(file_name_, offset, "expected a message length of at least 3 (the header) in the " + what() + ", found " + std::to_string(length));
    }
    if (length > limits_.max_message_bytes) {
      Fail(file_name_, offset, "expected a message length of at most " + std::to_string(limits_.max_message_bytes) +
                                   " in the " + what() + ", found " + std::to_string(length));
    }
    if (name.empty()) Fail(file_name_, offset, "expected a message name in the FMT of type " + std::to_string(type) + ", found none");
    MessageFormat f;
    f.defined = true;
    f.type = type;
    f.length = length;
    f.name = name;
    f.format_chars = format_chars;
    f.labels_text = labels_text;
    f.defined_at_byte = offset;
    const std::vector<std::string_view> labels = SplitLabels(labels_text);
    if (labels.size() != format_chars.size()) {
      Fail(file_name_, offset, "expected " + std::to_string(format_chars.size()) + " column labels for format " +
                                   Printable(format_chars) + " in the " + what() + ", found " + std::to_string(labels.size()));
    }
    std::size_t at = kHeaderBytes;
    f.columns.reserve(format_chars.size());
    for (std::size_t i = 0; i < format_chars.size(); ++i) {
      const std::optional<FormatChar> fc = DescribeFormatChar(format_chars[i]);
      if (!fc) {
        Fail(file_name_, offset, "expected a format character of abBcCdeEfghHiILMnNqQZ in the " + what() + ", found '" +
                                     Printable(format_chars.substr(i, 1)) + "'");
      }
      if (labels[i].empty()) Fail(file_name_, offset, "expected a label for column " + std::to_string(i) + " in the " + what() + ", found none");
      f.columns.push_back(Column{std::string(labels[i]), fc->type, static_cast<std::uint16_t>(at), fc->size_bytes, fc->divisor});
      at += fc->size_bytes;
    }
    if (at != length) {
      Fail(file_name_, offset, "expected length " + std::to_string(at) + " (3 + the sizes of format " + Printable(format_chars) +
                                   ") in the " + what() + ", found " + std::to_string(length));
    }
    AddFields(f);
    if (f.field_names.size() > limits_.max_fields_per_topic) {
      Fail(file_name_, offset, "expected at most " + std::to_string(limits_.max_fields_per_topic) + " fields in the " + what() +
                                   ", found " + std::to_string(f.field_names.size()));
    }
    if (type == kFmtType && (length != kFmtLength || format_chars != "BBnNZ")) {
      Fail(file_name_, offset, "expected FMT (type 128) to be BBnNZ of length 89, found " + Printable(format_chars) +
                                   " of length " + std::to_string(length));
    }
    AssignRole(f);
    return f;
  }

  /// Numeric columns become fields (string columns do not); `a` becomes NAME[0]..NAME[31].
  static void AddFields(MessageFormat& f) {
    f.field_names.reserve(f.columns.size());
    f.field_columns.reserve(f.columns.size());
    f.field_elements.reserve(f.columns.size());
    for (std::size_t i = 0; i < f.columns.size(); ++i) {
      const Column& c = f.columns[i];
      if (c.type == FieldType::kText) continue;
      if (c.type == FieldType::kInt16Array) {
        for (std::size_t k = 0; k < kArrayElements; ++k) {
          f.field_names.push_back(c.label + "[" + std::to_string(k) + "]");
          f.field_columns.push_back(static_cast<int>(i));
          f.field_elements.push_back(static_cast<std::uint8_t>(k));
        }
        continue;
      }
      if (c.label == "TimeUS" && IsInteger(c.type) && f.time_us_column < 0) f.time_us_column = static_cast<int>(i);
      f.field_names.push_back(c.label);
      f.field_columns.push_back(static_cast<int>(i));
      f.field_elements.push_back(0);
    }
  }

  std::optional<std::uint8_t> TakeFmtu(const MessageFormat& fmtu, const std::uint8_t* p) {
    const Column& type_column = fmtu.columns[static_cast<std::size_t>(fmtu.role_columns[0])];
    const Column& unit_column = fmtu.columns[static_cast<std::size_t>(fmtu.role_columns[1])];
    const Column& mult_column = fmtu.columns[static_cast<std::size_t>(fmtu.role_columns[2])];
    const std::optional<std::int64_t> type = ReadInteger(p + type_column.offset, type_column.type);
    if (!type || *type < 0 || *type > 255) return std::nullopt;  // names no type: nothing to attach it to
    const auto described = static_cast<std::uint8_t>(*type);
    FormatUnits& units = units_[described];
    const std::string_view unit_ids = ReadText(p + unit_column.offset, unit_column.size_bytes);
    const std::string_view mult_ids = ReadText(p + mult_column.offset, mult_column.size_bytes);
    if (units.generation != 0 && units.unit_ids == unit_ids && units.mult_ids == mult_ids) return described;
    units.unit_ids = unit_ids;
    units.mult_ids = mult_ids;
    units.generation = ++units_generation_;
    return described;
  }

  void TakeUnit(const MessageFormat& unit, const std::uint8_t* p) {
    const Column& id_column = unit.columns[static_cast<std::size_t>(unit.role_columns[0])];
    const Column& label_column = unit.columns[static_cast<std::size_t>(unit.role_columns[1])];
    const std::optional<std::int64_t> id = ReadInteger(p + id_column.offset, id_column.type);
    if (!id) return;
    unit_names_[static_cast<std::uint8_t>(*id)] = ReadText(p + label_column.offset, label_column.size_bytes);
  }

  void TakeMult(const MessageFormat& mult, const std::uint8_t* p) {
    const Column& id_column = mult.columns[static_cast<std::size_t>(mult.role_columns[0])];
    const Column& value_column = mult.columns[static_cast<std::size_t>(mult.role_columns[1])];
    const std::optional<std::int64_t> id = ReadInteger(p + id_column.offset, id_column.type);
    if (!id) return;
    const auto i = static_cast<std::uint8_t>(*id);
    const double value = RoundToFloatDigits(ReadNumber(p + value_column.offset, value_column.type));
    if (multipliers_[i] && std::memcmp(&*multipliers_[i], &value, sizeof value) == 0) return;
    multipliers_[i] = value;
    ++multiplier_generation_;
  }

  /// The scale of one numeric column: its format character's, else its FMTU multiplier's, else none.
  void ScaleFor(const Column& c, char mult_id, FieldDecoder& d) const {
    if (c.divisor > 0.0) {
      d.scale = Scale::kDivide;
      d.factor = c.divisor;
      return;
    }
    const std::optional<double>& m = multipliers_[static_cast<unsigned char>(mult_id)];
    if (!m || !std::isfinite(*m) || *m == 0.0 || *m == 1.0) return;
    if (*m > 0.0 && *m < 1.0) {
      const double reciprocal = 1.0 / *m;
      const double integral = std::round(reciprocal);
      d.scale = Scale::kDivide;
      d.factor = std::fabs(reciprocal - integral) <= 1e-9 * reciprocal ? integral : reciprocal;
    } else {
      d.scale = Scale::kMultiply;
      d.factor = *m;
    }
  }

  void BuildPlan(const MessageFormat& format, const FormatUnits& units, DecodePlan& plan) const {
    plan.fields.clear();
    for (std::size_t f = 0; f < format.field_columns.size(); ++f) {
      const auto column = static_cast<std::size_t>(format.field_columns[f]);
      const Column& c = format.columns[column];
      FieldDecoder d;
      d.offset = c.offset;
      d.type = c.type;
      if (c.type == FieldType::kInt16Array) {
        d.offset = static_cast<std::uint16_t>(c.offset + 2 * format.field_elements[f]);
        d.type = FieldType::kInt16;
      }
      ScaleFor(c, column < units.mult_ids.size() ? units.mult_ids[column] : '-', d);
      plan.fields.push_back(d);
    }
    plan.instance_column = -1;
    const std::size_t hash = units.unit_ids.find('#');
    if (hash != std::string::npos && hash < format.columns.size() && IsNumeric(format.columns[hash].type)) {
      plan.instance_column = static_cast<int>(hash);
    }
    plan.built_for_units = units.generation;
    plan.built_for_multipliers = multiplier_generation_;
    plan.built = true;
  }

  std::istream& in_;
  std::string_view file_name_;
  ReadLimits limits_;
  std::unique_ptr<std::uint8_t[]> buffer_;  ///< kReadBlockBytes, not zeroed
  std::size_t pos_ = 0, end_ = 0;
  std::uint64_t base_offset_ = 0;  ///< file offset of buffer_[0]
  bool eof_ = false;

  std::array<MessageFormat, 256> formats_;
  std::unordered_map<std::string, std::uint8_t> type_of_name_;
  std::array<FormatUnits, 256> units_;
  std::array<DecodePlan, 256> plans_;
  std::array<std::string, 256> unit_names_;
  std::array<std::optional<double>, 256> multipliers_;
  std::uint64_t units_generation_ = 0, multiplier_generation_ = 0;

  double time_s_ = 0.0;
  bool message_has_time_ = false;

  struct HeldBackRow {
    std::uint64_t offset;
    double time_s;
  };
  struct HeldBack {
    std::vector<std::uint8_t> bytes;  ///< whole messages, one after the other
    std::vector<HeldBackRow> rows;
  };
  std::array<HeldBack, 256> held_back_;
  std::array<bool, 256> rows_released_{};
  std::size_t held_back_bytes_ = 0;
  std::optional<std::uint64_t> held_back_overflow_at_;

  bool in_skip_run_ = false, skip_run_unknown_type_ = false;
  std::uint64_t skip_run_bytes_ = 0;
  std::uint64_t garbage_runs_ = 0, garbage_bytes_ = 0, first_garbage_at_ = 0;
  std::string first_garbage_bytes_;
  std::uint64_t unknown_type_messages_ = 0, unknown_type_bytes_ = 0, first_unknown_type_at_ = 0;
  int first_unknown_type_ = 0;

  std::optional<std::uint64_t> truncated_at_byte_;
  std::optional<std::string> truncated_warning_;
};

// ---------------------------------------------------------------------------------------------------
// The summary

class SummaryBuilder {
 public:
  SummaryBuilder(DataflashStream& stream, std::string_view file_name) : stream_(stream), file_name_(file_name) {}

  bool WantsRows(const MessageFormat&) const { return true; }

  void OnRow(const MessageFormat& format, const std::uint8_t*, std::uint64_t offset, double time_s, int instance) {
    CountRow(format, instance, time_s, offset);
  }

  void OnMessage(const MessageFormat& format, const std::uint8_t* message, std::uint64_t) {
    const double time_s = stream_.time_s();
    if (stream_.message_has_time()) {
      if (!any_time_ || time_s < start_time_s_) start_time_s_ = time_s;
      if (!any_time_ || time_s > end_time_s_) end_time_s_ = time_s;
      any_time_ = true;
    }
    switch (format.role) {
      case Role::kParm: TakeParameter(format, message, time_s); break;
      case Role::kMsg: TakeText(format, message, time_s); break;
      case Role::kVer: TakeVersion(format, message); break;
      default: break;
    }
    if (!IsHeaderRole(format.role)) data_started_ = true;
  }

  LogSummary Finish() {
    LogSummary s;
    s.format = "dataflash";
    s.start_time_s = start_time_s_;
    s.end_time_s = end_time_s_;
    for (std::size_t type = 0; type < counts_.size(); ++type) {
      if (counts_[type].empty()) continue;
      const MessageFormat& format = stream_.format(static_cast<std::uint8_t>(type));
      const std::vector<std::string> units = stream_.UnitsFor(format);
      for (const TopicCount& c : counts_[type]) {
        s.topics.push_back(TopicInfo{format.name, c.instance, format.field_names, units, c.rows, c.first_time_s, c.last_time_s});
      }
    }
    std::sort(s.topics.begin(), s.topics.end(), [](const TopicInfo& a, const TopicInfo& b) {
      return a.name != b.name ? a.name < b.name : a.instance < b.instance;
    });
    s.parameters.reserve(parameters_.size());
    for (auto& [name, p] : parameters_) s.parameters.push_back(std::move(p.start));
    s.parameter_changes = std::move(parameter_changes_);
    s.messages = std::move(messages_);
    s.info = std::move(info_);
    s.truncated_at_byte = stream_.truncated_at_byte();
    s.warnings = stream_.Warnings();
    return s;
  }

 private:
  struct TopicCount {
    int instance = 0;
    std::int64_t rows = 0;
    double first_time_s = 0.0, last_time_s = 0.0;
  };

  void CountRow(const MessageFormat& format, int instance, double time_s, std::uint64_t offset) {
    std::vector<TopicCount>& counts = counts_[format.type];
    std::size_t& last = last_count_[format.type];
    if (last >= counts.size() || counts[last].instance != instance) {
      last = static_cast<std::size_t>(std::find_if(counts.begin(), counts.end(), [&](const TopicCount& c) { return c.instance == instance; }) -
                                      counts.begin());
      if (last == counts.size()) {
        if (counts.size() >= kMaxInstancesPerType) {
          Fail(file_name_, offset, "expected at most " + std::to_string(kMaxInstancesPerType) + " instances of " +
                                       Printable(format.name) + ", found instance " + std::to_string(instance) + " beyond them");
        }
        counts.push_back(TopicCount{instance, 0, time_s, time_s});
      }
    }
    TopicCount& c = counts[last];
    ++c.rows;
    c.last_time_s = time_s;
  }

  /// PARM: the first value of a name is where it starts; a later different value is a change once
  /// data is flowing (before that, still the boot-time dump, which keeps the latest value).
  void TakeParameter(const MessageFormat& format, const std::uint8_t* message, double time_s) {
    const Column& name_column = format.columns[static_cast<std::size_t>(format.role_columns[0])];
    const Column& value_column = format.columns[static_cast<std::size_t>(format.role_columns[1])];
    const std::string_view name = ReadText(message + name_column.offset, name_column.size_bytes);
    const double value = ReadNumber(message + value_column.offset, value_column.type);
    std::optional<double> default_value;
    if (format.role_columns[2] >= 0) {
      const Column& default_column = format.columns[static_cast<std::size_t>(format.role_columns[2])];
      const double d = ReadNumber(message + default_column.offset, default_column.type);
      if (!std::isnan(d)) default_value = d;
    }
    auto it = parameters_.lower_bound(name);
    if (it == parameters_.end() || it->first != name) {
      parameters_.emplace_hint(it, std::string(name), ParameterState{Parameter{std::string(name), value, default_value, false}, value});
      return;
    }
    ParameterState& p = it->second;
    if (std::memcmp(&p.current_value, &value, sizeof value) == 0) return;
    p.current_value = value;
    if (!data_started_) {
      p.start.value = value;
      if (default_value) p.start.default_value = default_value;
      return;
    }
    parameter_changes_.push_back(ParameterChange{time_s, std::string(name), value});
  }

  void TakeText(const MessageFormat& format, const std::uint8_t* message, double time_s) {
    const Column& c = format.columns[static_cast<std::size_t>(format.role_columns[0])];
    messages_.push_back(LoggedMessage{time_s, -1, std::nullopt, std::string(ReadText(message + c.offset, c.size_bytes))});
  }

  /// VER's strings (firmware, board) as info, from the first VER.
  void TakeVersion(const MessageFormat& format, const std::uint8_t* message) {
    for (const Column& c : format.columns) {
      if (c.type != FieldType::kText) continue;
      info_.try_emplace(format.name + "." + c.label, std::string(ReadText(message + c.offset, c.size_bytes)));
    }
  }

  DataflashStream& stream_;
  std::string_view file_name_;
  std::array<std::vector<TopicCount>, 256> counts_;
  std::array<std::size_t, 256> last_count_{};
  bool any_time_ = false, data_started_ = false;
  double start_time_s_ = 0.0, end_time_s_ = 0.0;
  struct ParameterState {
    Parameter start;
    double current_value = 0.0;  ///< the latest logged, to tell a change from a repeat
  };
  std::map<std::string, ParameterState, std::less<>> parameters_;  ///< by name, as the summary lists them
  std::vector<ParameterChange> parameter_changes_;
  std::vector<LoggedMessage> messages_;
  std::map<std::string, std::string> info_;
};

// ---------------------------------------------------------------------------------------------------
// One topic

class TopicCollector {
 public:
  TopicCollector(DataflashStream& stream, std::string_view topic, int instance)
      : stream_(stream), topic_(topic), instance_(instance) {
    wanted_.fill(-1);
  }

  void OnMessage(const MessageFormat&, const std::uint8_t*, std::uint64_t) {}

  bool WantsRows(const MessageFormat& format) {
    std::int8_t& wanted = wanted_[format.type];
    if (wanted < 0) wanted = format.name == topic_ ? 1 : 0;  // a type keeps its FMT (or the read fails)
    return wanted == 1;
  }

  void OnRow(const MessageFormat& format, const std::uint8_t* message, std::uint64_t, double time_s, int instance) {
    if (instance != instance_) return;
    const DecodePlan& plan = stream_.PlanFor(format);
    if (!type_) {
      type_ = format.type;
      columns_.resize(plan.fields.size());
      first_time_s_ = time_s;
    }
    time_s_.push_back(time_s);
    for (std::size_t f = 0; f < plan.fields.size(); ++f) columns_[f].push_back(plan.fields[f].Decode(message));
  }

  Topic Finish(std::string_view file_name) {
    if (!type_) {
      Fail(file_name, stream_.bytes_seen(), "expected a message of topic " + Printable(topic_) + " instance " +
                                                std::to_string(instance_) + ", found none in the log");
    }
    const MessageFormat& format = stream_.format(*type_);
    Topic t;
    t.info = TopicInfo{format.name, instance_, format.field_names, stream_.UnitsFor(format),
                       static_cast<std::int64_t>(time_s_.size()), first_time_s_, time_s_.back()};
    t.time_s = std::move(time_s_);
    t.columns = std::move(columns_);
    return t;
  }

 private:
  DataflashStream& stream_;
  std::string_view topic_;
  int instance_;
  std::array<std::int8_t, 256> wanted_{};
  std::optional<std::uint8_t> type_;
  double first_time_s_ = 0.0;
  std::vector<double> time_s_;
  std::vector<std::vector<double>> columns_;
};

}  // namespace

bool LooksLikeDataflash(std::string_view first_bytes) {
  const std::uint8_t expected[8] = {kHeader1, kHeader2, kFmtType, kFmtType, static_cast<std::uint8_t>(kFmtLength), 'F', 'M', 'T'};
  if (first_bytes.size() < kHeaderBytes) return false;
  const std::size_t n = std::min(first_bytes.size(), sizeof expected);
  return std::memcmp(first_bytes.data(), expected, n) == 0;
}

LogSummary ReadDataflashSummary(std::istream& in, std::string_view file_name, const ReadLimits& limits) {
  DataflashStream stream(in, file_name, limits);
  SummaryBuilder summary(stream, file_name);
  stream.Run(summary);
  return summary.Finish();
}

Topic ReadDataflashTopic(std::istream& in, std::string_view file_name, std::string_view topic, int instance,
                         const ReadLimits& limits) {
  DataflashStream stream(in, file_name, limits);
  TopicCollector collector(stream, topic, instance);
  stream.Run(collector);
  return collector.Finish(file_name);
}

}  // namespace quadtune::logs
