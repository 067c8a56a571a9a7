// Reading blackbox CSV (see blackbox_csv.hpp for the formats and the sources they come from). The file is
// read in 1 MiB blocks and split into lines in place. A row of plain decimals (blackbox_decode's
// integers, the extracts' %g values) is read 16 bytes at a time without a branch on the length of a
// number, its two halves at once (ParseRowInHalves, ParseCellFast: exact, Clinger's fast path); any other
// row cell by cell, with std::from_chars for what is not a plain decimal of at most 15 digits.
#include "io/logs/blackbox_csv.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>

#include "io/logs/csv_cells.hpp"

#if defined(__SSE2__) && defined(__x86_64__)
#define QUADTUNE_BLACKBOX_CSV_SSE2 1
#include <emmintrin.h>
#endif

namespace quadtune::logs {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kBlockBytes = std::size_t{1} << 20;
/// Zero bytes the line buffer keeps after its last byte: a row's cells are read 16 bytes at a time (8
/// without SSE2), a read starting at most at the line's end (see ParseCellFast).
constexpr std::size_t kPaddingBytes = 16;
constexpr std::size_t kMaxPreambleLines = 4096;
/// An interval this many times the median one is a dropout.
constexpr double kDropoutIntervalFactor = 5.0;

// ---------------------------------------------------------------------------------------------- errors

/// A cell or line as it appears in a message: quoted, at most 40 characters.
std::string Quoted(std::string_view text) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "\"";
  out.append(text.substr(0, kMaxShown));
  if (text.size() > kMaxShown) out += "...";
  out += '"';
  return out;
}

std::string NumberText(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

[[noreturn]] void Fail(std::string_view file_name, std::int64_t line, std::string_view expected,
                       std::string_view found) {
  std::string message(file_name);
  message += ':' + std::to_string(line) + ": expected ";
  message.append(expected);
  message += ", found ";
  message.append(found);
  throw LogFormatError(message);
}

// ----------------------------------------------------------------------------------------------- lines

struct Line {
  std::string_view text;          ///< without the line end (LF or CRLF) and, on line 1, without a BOM
  std::int64_t number = 0;        ///< 1-based
  std::uint64_t offset = 0;       ///< byte offset of the line's first byte in the file
  bool ended_by_newline = true;   ///< false for a last line the file cuts off before its LF
};

/// Lines of a stream read in large blocks; a line's text stays valid until the next call of Next().
/// The byte just after a line's text is readable and is its line end ('\r' or '\n') or, for a last line
/// without one, a zero; kPaddingBytes - 1 more bytes after that are readable too.
class LineReader {
 public:
  LineReader(std::istream& in, std::string_view file_name, std::size_t max_line_bytes)
      : in_(in), file_name_(file_name), max_line_bytes_(max_line_bytes) {}

  bool Next(Line& line) {
    for (;;) {
      const char* start = buffer_.get() + begin_;
      const std::size_t available = end_ - begin_;
      const void* newline = available == 0 ? nullptr : std::memchr(start, '\n', available);
      if (newline != nullptr) {
        const auto length = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
        Emit(line, start, length, true);
        begin_ += length + 1;
        offset_ += length + 1;
        return true;
      }
      if (available > max_line_bytes_) {
        Fail(file_name_, line_number_ + 1, "a line of at most " + std::to_string(max_line_bytes_) + " bytes",
             "a longer one");
      }
      if (at_end_) {
        if (available == 0) return false;
        Emit(line, start, available, false);
        begin_ = end_;
        offset_ += available;
        return true;
      }
      Refill();
    }
  }

  /// Bytes of the stream up to the end of the last line returned.
  std::uint64_t bytes_consumed() const { return offset_; }

 private:
  // (Pointer and length kept apart: a string_view edited in place went through memory, and reading it
  // back whole right after writing its halves stalled every line.)
  void Emit(Line& line, const char* start, std::size_t length, bool ended_by_newline) {
    if (length != 0 && start[length - 1] == '\r') --length;
    if (line_number_ == 0 && length >= 3 && std::memcmp(start, "\xEF\xBB\xBF", 3) == 0) {
      start += 3;
      length -= 3;
    }
    line.text = std::string_view(start, length);
    line.number = ++line_number_;
    line.offset = offset_;
    line.ended_by_newline = ended_by_newline;
  }

  /// Moves the unread tail to the front and appends one block from the stream (the buffer is not
  /// zero-filled: only the padding after the last byte read is).
  void Refill() {
    if (begin_ > 0) {
      std::memmove(buffer_.get(), buffer_.get() + begin_, end_ - begin_);
      end_ -= begin_;
      begin_ = 0;
    }
    if (capacity_ < end_ + kBlockBytes + kPaddingBytes) {
      const std::size_t capacity = std::max(2 * capacity_, end_ + kBlockBytes + kPaddingBytes);
      auto bigger = std::make_unique_for_overwrite<char[]>(capacity);
      if (end_ > 0) std::memcpy(bigger.get(), buffer_.get(), end_);
      buffer_ = std::move(bigger);
      capacity_ = capacity;
    }
    in_.read(buffer_.get() + end_, static_cast<std::streamsize>(kBlockBytes));
    const auto got = static_cast<std::size_t>(in_.gcount());
    end_ += got;
    std::memset(buffer_.get() + end_, 0, kPaddingBytes);
    if (got < kBlockBytes) at_end_ = true;
  }

  std::istream& in_;
  std::string_view file_name_;
  std::size_t max_line_bytes_;
  std::unique_ptr<char[]> buffer_;
  std::size_t capacity_ = 0;
  std::size_t begin_ = 0, end_ = 0;
  bool at_end_ = false;
  std::int64_t line_number_ = 0;
  std::uint64_t offset_ = 0;
};

// ----------------------------------------------------------------------------------------------- cells

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

/// p past any blanks; one comparison when there are none (a digit, sign, dot or comma is above ' ').
[[gnu::always_inline]] inline const char* SkipBlanks(const char* p) {
  if (static_cast<unsigned char>(*p) <= ' ') [[unlikely]] {
    while (IsBlank(*p)) ++p;
  }
  return p;
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
  return text;
}

/// A plain decimal `[-+]digits[.digits]` of at most 15 digits starting at p: its value in `out` and the
/// end of its text, or nullptr for anything else (no digits, an exponent, more digits). Exact: the
/// digits form an integer below 2^53 and 10^k (k <= 15) is exact, so one division rounds correctly and
/// gives what std::from_chars gives (Clinger's fast path).
[[gnu::always_inline]] inline const char* ParsePlainDecimal(const char* p, const char* end, double& out) {
  static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  const bool negative = p < end && *p == '-';
  if (p < end && (*p == '-' || *p == '+')) ++p;
  std::uint64_t mantissa = 0;
  int digits = 0, fraction_digits = 0;
  for (; p < end && static_cast<unsigned>(*p - '0') <= 9u; ++p, ++digits) {
    mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
  }
  if (p < end && *p == '.') {
    for (++p; p < end && static_cast<unsigned>(*p - '0') <= 9u; ++p, ++digits, ++fraction_digits) {
      mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
    }
  }
  if (digits == 0 || digits > 15 || (p < end && (*p == 'e' || *p == 'E'))) return nullptr;
  double value = static_cast<double>(mantissa);
  if (fraction_digits > 0) value /= kPow10[fraction_digits];
  out = negative ? -value : value;
  return p;
}

// The row fast path: a plain decimal read 16 bytes at a time, without a branch on how many digits it
// has (the lengths of %g fractions vary from cell to cell) and without bounds checks. It relies on what
// LineReader guarantees: the byte after a line's text is '\r', '\n' or 0 (never a digit, '.', sign,
// blank or comma), so nothing past the line's end is taken for part of a cell, and the kPaddingBytes
// after it are readable.

#if defined(QUADTUNE_BLACKBOX_CSV_SSE2)

/// Bytes 0 .. k-1 set, the others clear (k = 0 .. 16).
[[gnu::always_inline]] inline __m128i FirstBytes(unsigned k) {
  alignas(64) static constexpr unsigned char kSetThenClear[32] = {
      0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(kSetThenClear + 16 - k));
}

/// A plain decimal `[-+]digits[.digits]` whose text ends within the 16 bytes after its sign (at most 15
/// digits), at p in a line from LineReader: its value in `out` and the end of its text, or nullptr for
/// anything else (the caller then takes the general path: ParseNumber, std::from_chars).
///
/// With a = the integer digits and b = where the number ends, the 16 bytes "0, integer digits, fraction
/// digits, zeros" (the integer digits moved up over the dot) write the integer v = m * 10^(15 - a - f),
/// m the number's digits without the dot, f the fraction digits; v < 10^15 < 2^53 (its first digit is
/// the 0), so it converts to double exactly, and the number is v / 10^(15 - a): one correctly rounded
/// division of exact values (10^k is exact for k <= 22), which is what std::from_chars and strtod give
/// (Clinger's fast path; for an integer the quotient is exact).
[[gnu::always_inline]] inline const char* ParseCellFast(const char* p, double& out) {
  // +-10^k: v / -10^k is -(v / 10^k) exactly; "-0" gives -0.0, as strtod reads it.
  static constexpr double kPow10[2][16] = {
      {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15},
      {-1e0, -1e1, -1e2, -1e3, -1e4, -1e5, -1e6, -1e7, -1e8, -1e9, -1e10, -1e11, -1e12, -1e13, -1e14, -1e15}};
  const bool negative = *p == '-';
  p += static_cast<int>(negative) | static_cast<int>(*p == '+');
  const __m128i text = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i values = _mm_sub_epi8(text, _mm_set1_epi8('0'));  // a digit's value; anything for others
  const __m128i is_digit = _mm_cmpeq_epi8(_mm_min_epu8(values, _mm_set1_epi8(9)), values);
  // Bit k: byte k is not a digit (bits 16 and up are set, so that nothing is all digits).
  const unsigned non_digits = ~static_cast<unsigned>(_mm_movemask_epi8(is_digit));
  const auto dots = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(text, _mm_set1_epi8('.'))));
  const auto a = static_cast<unsigned>(__builtin_ctz(non_digits));  // the integer digits, 0 .. 16
  const bool dot = (dots & non_digits & (0u - non_digits)) != 0;      // byte a (the lowest bit) is the dot
  // The number's end, a .. 16: the first non-digit, or the next one after the dot.
  const auto b = static_cast<unsigned>(__builtin_ctz(dot ? non_digits & (non_digits - 1) : non_digits));
  if ((b > 15) | (b == static_cast<unsigned>(dot))) return nullptr;  // no end within the 16 bytes, or no digit
  const __m128i up_to_a = FirstBytes(a + 1);
  const __m128i digits = _mm_or_si128(_mm_and_si128(_mm_slli_si128(values, 1), up_to_a),
                                      _mm_andnot_si128(up_to_a, _mm_and_si128(values, FirstBytes(b))));
  // Their number: pairs of digits, then 4 and 8 digits in 32-bit lanes (16-bit products are exact).
  const __m128i zero = _mm_setzero_si128();
  const __m128i tens = _mm_set_epi16(1, 10, 1, 10, 1, 10, 1, 10);
  const __m128i pairs = _mm_packs_epi32(_mm_madd_epi16(_mm_unpacklo_epi8(digits, zero), tens),
                                        _mm_madd_epi16(_mm_unpackhi_epi8(digits, zero), tens));
  const __m128i fours = _mm_madd_epi16(pairs, _mm_set_epi16(1, 100, 1, 100, 1, 100, 1, 100));
  const __m128i eights =
      _mm_madd_epi16(_mm_packs_epi32(fours, fours), _mm_set_epi16(1, 10000, 1, 10000, 1, 10000, 1, 10000));
  const auto both = static_cast<std::uint64_t>(_mm_cvtsi128_si64(eights));
  const std::uint64_t v = (both & 0xFFFFFFFFu) * 100000000u + (both >> 32);
  out = static_cast<double>(static_cast<std::int64_t>(v)) / kPow10[negative][15 - a];
  return p + b;
}

#else  // without SSE2 (x86-64 always has it): 8 bytes at a time in a 64-bit word

bool IsDigit(char c) { return static_cast<unsigned>(c - '0') <= 9u; }

/// 8 bytes from p, the first in the low byte.
[[gnu::always_inline]] inline std::uint64_t Load8(const char* p) {
  std::uint64_t word;
  std::memcpy(&word, p, sizeof word);
  if constexpr (std::endian::native == std::endian::big) word = __builtin_bswap64(word);
  return word;
}

/// 8 bytes from p with '0' taken off each (a digit becomes 0..9, exactly: x ^ 0x30 maps '0'..'9' onto
/// 0..9 and nothing else there).
[[gnu::always_inline]] inline std::uint64_t LoadDigits8(const char* p) { return Load8(p) ^ 0x3030303030303030u; }

/// How many of the bytes of `x` (from LoadDigits8), from the first, are digits: 0..8. A byte is a digit
/// iff it is <= 9, and x + 0x76 sets the top bit of any other (a carry out of a byte goes into the next
/// byte only from a byte that is already marked, so the first marked byte is right).
[[gnu::always_inline]] inline int LeadingDigitCount(std::uint64_t x) {
  const std::uint64_t non_digit = ((x + 0x7676767676767676u) | x) & 0x8080808080808080u;
  // Byte k's mark moved to bit 8k, and bit 63 set so that 8 digits give 8 (no branch for a zero word):
  // (8k + 7) >> 3 = k, (63 + 7) >> 3 = 8.
  return (std::countr_zero((non_digit >> 7) | (std::uint64_t{1} << 63)) + 7) >> 3;
}

/// The number the first n (0..8) digits of `x` (from LoadDigits8) write.
[[gnu::always_inline]] inline std::uint64_t LeadingDigitsValue(std::uint64_t x, int n) {
  // The n digits moved to the top bytes, zero bytes (leading zero digits) below them: x << (64 - 8n)
  // as a product (one instruction, where a shift by a variable count takes three), 0 for n = 0.
  static constexpr std::uint64_t kToTop[] = {0,
                                             std::uint64_t{1} << 56,
                                             std::uint64_t{1} << 48,
                                             std::uint64_t{1} << 40,
                                             std::uint64_t{1} << 32,
                                             std::uint64_t{1} << 24,
                                             std::uint64_t{1} << 16,
                                             std::uint64_t{1} << 8,
                                             1};
  x *= kToTop[n];
  x = x * 10 + (x >> 8);  // pairs of digits, in every other byte
  return ((x & 0x000000FF000000FFu) * (100 + (1000000ull << 32)) +
          ((x >> 16) & 0x000000FF000000FFu) * (1 + (10000ull << 32))) >> 32;
}

/// A plain decimal `[-+]digits[.digits]` of at most 15 digits at p in a line from LineReader: its value
/// in `out` and the end of its text, or nullptr for anything else (the caller then takes the general
/// path: ParseNumber, std::from_chars). Exact: the digits form an integer m < 10^15 < 2^53, converted
/// to double exactly; an integer is m itself, a decimal with k fraction digits m / 10^k, one correctly
/// rounded division of exact values (10^k is exact for k <= 22), which is what std::from_chars and
/// strtod give (Clinger's fast path).
[[gnu::always_inline]] inline const char* ParseCellFast(const char* p, double& out) {
  static constexpr std::uint64_t kPow10[] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};
  // +-1, and +-10^k: m * -1 and m / -10^k are -m and -(m / 10^k) exactly; "-0" gives -0.0, as strtod.
  static constexpr double kSign[2] = {1.0, -1.0};
  static constexpr double kPow10Double[2][16] = {
      {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15},
      {-1e0, -1e1, -1e2, -1e3, -1e4, -1e5, -1e6, -1e7, -1e8, -1e9, -1e10, -1e11, -1e12, -1e13, -1e14, -1e15}};
  const bool negative = *p == '-';
  p += static_cast<int>(negative) | static_cast<int>(*p == '+');
  // The integer part, 8 digits at a time (more than 8 only in long integers such as µs timestamps).
  std::uint64_t x = LoadDigits8(p);
  int n = LeadingDigitCount(x);
  std::uint64_t mantissa = LeadingDigitsValue(x, n);
  int digits = n;
  p += n;
  while (n == 8) {
    x = LoadDigits8(p);
    n = LeadingDigitCount(x);
    digits += n;
    if (digits > 15) return nullptr;
    mantissa = mantissa * kPow10[n] + LeadingDigitsValue(x, n);
    p += n;
  }
  if (*p != '.') {  // an integer (no division)
    if (digits == 0) return nullptr;
    // mantissa < 10^15: converted as a signed integer (one instruction on x86-64), exactly.
    out = static_cast<double>(static_cast<std::int64_t>(mantissa)) * kSign[negative];
    return p;
  }
  // The fraction: its first 8 digits without a branch on how many there are; a ninth is rare.
  ++p;
  x = LoadDigits8(p);
  n = LeadingDigitCount(x);
  mantissa = mantissa * kPow10[n] + LeadingDigitsValue(x, n);
  int fraction_digits = n;
  p += n;
  if (IsDigit(*p)) [[unlikely]] {  // a ninth digit (*p is the first non-digit when n < 8)
    do {
      x = LoadDigits8(p);
      n = LeadingDigitCount(x);
      fraction_digits += n;
      if (fraction_digits > 15) return nullptr;
      mantissa = mantissa * kPow10[n] + LeadingDigitsValue(x, n);
      p += n;
    } while (n == 8);
  }
  digits += fraction_digits;
  if (static_cast<unsigned>(digits - 1) >= 15u) return nullptr;  // none, or more than 15
  out = static_cast<double>(static_cast<std::int64_t>(mantissa)) / kPow10Double[negative][fraction_digits];
  return p;
}

#endif

/// A numeric cell: empty → NaN; plain decimals by ParsePlainDecimal; anything else through
/// std::from_chars (exponents, long digit strings, nan, inf), which must consume the whole cell.
bool ParseNumber(std::string_view cell, double& out) {
  if (cell.empty()) {
    out = kNaN;
    return true;
  }
  const char* p = cell.data();
  const char* const end = p + cell.size();
  if (ParsePlainDecimal(p, end, out) == end) return true;
  if (*p == '+') ++p;
  const auto result = std::from_chars(p, end, out);
  return result.ec == std::errc() && result.ptr == end;
}

// ------------------------------------------------------------------------------------------- the header

/// `name (unit)` → {name, unit}; a name without one is returned whole with an empty unit.
std::pair<std::string, std::string> SplitNameAndUnit(const std::string& cell) {
  if (cell.size() < 4 || cell.back() != ')') return {cell, ""};
  const std::size_t open = cell.rfind(" (");
  if (open == std::string::npos) return {cell, ""};
  return {std::string(Trim(std::string_view(cell).substr(0, open))), cell.substr(open + 2, cell.size() - open - 3)};
}

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

/// The unit a column's name gives by its suffix (`gyro_x_rad_s`), longest suffixes first.
std::string UnitFromNameSuffix(std::string_view name) {
  static const std::pair<std::string_view, std::string_view> kSuffixUnits[] = {
      {"_rad_s", "rad/s"}, {"_deg_s", "deg/s"}, {"_m_s2", "m/s^2"}, {"_m_s", "m/s"}, {"_dshot", "dshot"},
      {"_rpm", "rpm"},     {"_hz", "Hz"},       {"_us", "us"},      {"_ms", "ms"},   {"_s", "s"}};
  for (const auto& [suffix, unit] : kSuffixUnits) {
    if (name.size() > suffix.size() && EndsWith(name, suffix)) return std::string(unit);
  }
  return "";
}

/// n of `prefix[n]` (`motor[3]`), if `name` has that form.
std::optional<int> BracketIndex(std::string_view name, std::string_view prefix) {
  if (name.size() < prefix.size() + 3 || name.substr(0, prefix.size()) != prefix) return std::nullopt;
  std::string_view rest = name.substr(prefix.size());
  if (rest.front() != '[' || rest.back() != ']') return std::nullopt;
  rest = rest.substr(1, rest.size() - 2);
  int index = 0;
  const auto result = std::from_chars(rest.data(), rest.data() + rest.size(), index);
  if (result.ec != std::errc() || result.ptr != rest.data() + rest.size() || index < 0) return std::nullopt;
  return index;
}

/// N of `prefixN` + `suffix` (`motor0_dshot`, `omega2_rad_s`), if `name` has that form.
std::optional<int> NumberedIndex(std::string_view name, std::string_view prefix, std::string_view suffix) {
  if (name.size() <= prefix.size() + suffix.size() || name.substr(0, prefix.size()) != prefix ||
      !EndsWith(name, suffix)) {
    return std::nullopt;
  }
  const std::string_view digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  int index = 0;
  const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  if (result.ec != std::errc() || result.ptr != digits.data() + digits.size() || index < 0) return std::nullopt;
  return index;
}

/// The motor index of a command column: motor[i], motorN, motorN_dshot, motorN_us, motorN_pwm.
std::optional<int> MotorCommandIndex(std::string_view name) {
  if (auto i = BracketIndex(name, "motor")) return i;
  for (std::string_view suffix : {"_dshot", "_us", "_pwm", ""}) {
    if (auto i = NumberedIndex(name, "motor", suffix)) return i;
  }
  return std::nullopt;
}

/// How one time column turns into seconds.
struct TimeColumnKind {
  int priority = 0;  ///< higher wins; 0 = not a time column
  double units_per_second = 1.0;  ///< divided by (correctly rounded seconds: 1983 us -> 0.001983 s)
};

TimeColumnKind TimeColumnOf(std::string_view name, std::string_view unit) {
  if (name == "time") {
    if (unit == "us" || unit.empty()) return {3, 1e6};  // no unit: Blackbox Explorer's raw time, in µs
    if (unit == "ms") return {3, 1e3};
    if (unit == "s") return {3, 1.0};
    return {};
  }
  if (name == "time_us") return {2, 1e6};
  if (name == "time_s") return {1, 1.0};
  return {};
}

struct Header {
  std::vector<std::string> fields, units, cells_as_written;
  std::vector<char> text_column;  ///< a `(flags)` column: text cells read as NaN, not refused
  std::size_t cells_allowed = 0;  ///< fields, plus one for an empty trailing header column
  std::size_t time_column = 0;
  double time_units_per_second = 1.0;
  std::int64_t line_number = 0;
  std::map<std::string, std::string> preamble;
  std::vector<std::string> warnings;
};

bool HasTimeColumn(const std::vector<std::string>& cells) {
  return std::any_of(cells.begin(), cells.end(), [](const std::string& cell) {
    const auto [name, unit] = SplitNameAndUnit(cell);
    return TimeColumnOf(name, unit).priority > 0;
  });
}

/// `H name:value` (a raw blackbox header line) or `"name","value"` (Blackbox Explorer's CSV export) in
/// front of the field names; false for anything else.
bool ReadPreambleLine(std::string_view text, const std::vector<std::string>& cells,
                      std::map<std::string, std::string>& preamble) {
  if (text.substr(0, 2) == "H ") {
    const std::size_t colon = text.find(':');
    if (colon == std::string_view::npos) return false;
    preamble[std::string(Trim(text.substr(2, colon - 2)))] = std::string(Trim(text.substr(colon + 1)));
    return true;
  }
  if (cells.size() == 2 && !cells[0].empty() && Trim(text).substr(0, 1) == "\"") {  // the export quotes both
    preamble[cells[0]] = cells[1];
    return true;
  }
  return false;
}

bool IsCommentLine(std::string_view text) {
  text = Trim(text);
  return !text.empty() && text.front() == '#';
}

/// Builds the column model from the header cells (units cut off the names, the time column chosen).
Header HeaderFromCells(std::vector<std::string> cells, std::int64_t line_number, std::string_view file_name,
                       const ReadLimits& limits) {
  Header header;
  header.line_number = line_number;
  header.cells_allowed = cells.size();
  if (cells.size() > 1 && cells.back().empty()) cells.pop_back();  // "a,b,c," : a trailing empty column
  if (cells.size() > limits.max_fields_per_topic) {
    Fail(file_name, line_number, "at most " + std::to_string(limits.max_fields_per_topic) + " columns",
         std::to_string(cells.size()));
  }
  int best_time_priority = 0;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    auto [name, unit] = SplitNameAndUnit(cells[i]);
    if (name.empty()) {
      name = "column" + std::to_string(i + 1);
      header.warnings.push_back(std::string(file_name) + ":" + std::to_string(line_number) + ": column " +
                                std::to_string(i + 1) + " has no name; called it " + name);
    }
    if (!seen.insert(name).second) {
      header.warnings.push_back(std::string(file_name) + ":" + std::to_string(line_number) + ": column name " +
                                Quoted(name) + " appears more than once; Column() finds the first");
    }
    const TimeColumnKind time_kind = TimeColumnOf(name, unit);
    if (time_kind.priority > best_time_priority) {
      best_time_priority = time_kind.priority;
      header.time_column = i;
      header.time_units_per_second = time_kind.units_per_second;
    }
    if (unit.empty()) unit = UnitFromNameSuffix(name);
    if (unit.empty() && BracketIndex(name, "eRPM")) unit = "eRPM/100";  // Betaflight blackbox.c, see header
    if (unit.empty() && name == "time") unit = "us";
    header.text_column.push_back(static_cast<char>(unit == "flags"));
    header.fields.push_back(std::move(name));
    header.units.push_back(std::move(unit));
    header.cells_as_written.push_back(std::move(cells[i]));
  }
  if (best_time_priority == 0) {
    Fail(file_name, line_number, "a time column (time (us), time, time_us or time_s) in the header",
         "none");
  }
  return header;
}

// ------------------------------------------------------------------------------------------- the parser

/// Where a row's cells go: cell i at first[i * stride] (stride 1: a row of doubles; more: a column each).
struct RowOut {
  double* first;
  std::size_t stride;
  double& operator[](std::size_t i) const { return first[i * stride]; }
};

/// The header, then one row at a time: the cells as doubles and the row's time in the time column's unit.
class BlackboxCsvParser {
 public:
  BlackboxCsvParser(std::istream& in, std::string_view file_name)
      : file_name_(file_name), lines_(in, file_name, ReadLimits{}.max_message_bytes) {
    ReadHeader();
    header_bytes_ = lines_.bytes_consumed();
  }

  const Header& header() const { return header_; }

  /// Fills `values` (resized to the fields) with the next row; false after the last one.
  bool NextRow(std::vector<double>& values, double& time_raw) {
    if (values.size() != header_.fields.size()) values.resize(header_.fields.size());
    return NextRow(RowOut{values.data(), 1}, time_raw);
  }

  /// The same into `values[0 .. fields)`.
  bool NextRow(RowOut values, double& time_raw) {
    Line line;
    while (lines_.Next(line)) {
      if (line.text.empty() || IsBlank(line.text.front()) || line.text.front() == '#') {
        if (Trim(line.text).empty()) continue;
        if (IsCommentLine(line.text)) {
          ++comment_lines_;
          continue;
        }
      }
      const std::size_t cells = ParseRow(line, values);
      if (cells < header_.fields.size()) {
        if (!line.ended_by_newline) {  // the file stops inside its last row
          truncated_at_byte_ = line.offset;
          truncated_line_ = line.number;
          truncated_cells_ = cells;
          return false;
        }
        // Refused rather than NaN-filled: a 2-byte row would otherwise claim 8 bytes for every column.
        Fail(file_name_, line.number,
             std::to_string(header_.fields.size()) + " cells (as in the header on line " +
                 std::to_string(header_.line_number) + ")",
             std::to_string(cells) + " cells");
      }
      time_raw = values[header_.time_column];
      CheckTime(line.number, time_raw);
      return true;
    }
    return false;
  }

  /// The reader's warnings: header oddities, a cut last row.
  std::vector<std::string> Warnings() const {
    std::vector<std::string> warnings = header_.warnings;
    const std::string where = std::string(file_name_) + ":";
    if (truncated_at_byte_) {
      warnings.push_back(where + std::to_string(truncated_line_) + ": the file stops inside its last row (" +
                         std::to_string(truncated_cells_) + " of " + std::to_string(header_.fields.size()) +
                         " cells, no line end) at byte " + std::to_string(*truncated_at_byte_) +
                         "; read the rows before it");
    }
    return warnings;
  }

  std::optional<std::uint64_t> truncated_at_byte() const { return truncated_at_byte_; }
  std::uint64_t bytes_consumed() const { return lines_.bytes_consumed(); }
  /// Bytes up to the end of the header line (and the lines before it).
  std::uint64_t header_bytes() const { return header_bytes_; }
  std::int64_t comment_lines() const { return comment_lines_; }

 private:
  void ReadHeader() {
    Line line;
    std::size_t preamble_lines = 0;
    while (lines_.Next(line)) {
      if (Trim(line.text).empty()) continue;
      if (IsCommentLine(line.text)) {
        ++comment_lines_;
        continue;
      }
      bool bad_quote = false;
      std::vector<std::string> cells = SplitCsvCells(line.text, &bad_quote);
      if (bad_quote) Fail(file_name_, line.number, "a header of comma-separated names", Quoted(line.text));
      if (HasTimeColumn(cells)) {
        header_ = HeaderFromCells(std::move(cells), line.number, file_name_, ReadLimits{});
        header_.preamble = std::move(preamble_);
        return;
      }
      if (++preamble_lines > kMaxPreambleLines || !ReadPreambleLine(line.text, cells, preamble_)) {
        Fail(file_name_, line.number, "a header line of field names with time (us), time, time_us or time_s",
             Quoted(line.text));
      }
    }
    Fail(file_name_, line.number + 1, "a header line of field names", "the end of the file");
  }

  /// Parses the cells of one data row into `values`; returns how many cells the row has (at most the
  /// fields). Lines without quotes, nearly all, take the one-pass path; a line with a quote is read
  /// again by ParseQuotedRow from its first cell.
  std::size_t ParseRow(const Line& line, RowOut values) {
    std::size_t cells = ParseRowInHalves(line, values);
    if (cells == kNotOneCellPerField) cells = ParseUnquotedRow(line, values);
    if (cells == kHasQuote) cells = ParseQuotedRow(line, values);
    if (cells > header_.cells_allowed) {
      Fail(file_name_, line.number,
           "at most " + std::to_string(header_.cells_allowed) + " cells (as in the header on line " +
               std::to_string(header_.line_number) + ")",
           std::to_string(cells) + " cells");
    }
    return std::min(cells, header_.fields.size());
  }

  /// ParseUnquotedRow's answer for a line with a quote in it.
  static constexpr std::size_t kHasQuote = std::numeric_limits<std::size_t>::max();
  /// ParseRowInHalves's answer for a row that is not one plain decimal per field.
  static constexpr std::size_t kNotOneCellPerField = kHasQuote - 1;

  /// The cell at p when it is a plain decimal (blanks before it allowed): its value in `out` and the end
  /// of the number, else nullptr.
  [[gnu::always_inline]] static const char* ReadPlainCell(const char* p, double& out) {
    return ParseCellFast(SkipBlanks(p), out);
  }

  /// A row of plain decimals, one cell per field, nearly every row: read as two halves at once, the
  /// second from the first comma after the middle of the line, a cell of each in turn. (A cell is read
  /// from where the one before it ends, so one half alone keeps the processor waiting on each cell's
  /// digits; two halves give it two cells to work on at a time.) Returns the fields, or
  /// kNotOneCellPerField for any other row (nothing is stored then that ParseUnquotedRow does not
  /// store again, from the first cell, with the same values).
  [[gnu::noinline]] std::size_t ParseRowInHalves(const Line& line, RowOut values) {
    const std::size_t fields = header_.fields.size();
    const char* const begin = line.text.data();
    const std::size_t size = line.text.size();
    const char* const end = begin + size;
    if (fields < 4 || size < 8) return kNotOneCellPerField;
    const std::size_t hint = split_hint_ < size ? split_hint_ : size / 2;
    const void* comma = std::memchr(begin + hint, ',', size - hint);
    if (comma == nullptr) return kNotOneCellPerField;
    const char* const split = static_cast<const char*>(comma);
    if (second_half_.size() < fields) second_half_.resize(fields);
    const std::size_t stride = values.stride;
    double* out_a = values.first;
    double* const second_out = second_half_.data();
    double* out_b = second_out;
    std::size_t first_cells = 0;
    const char* a = begin;
    const char* b = split + 1;
    std::size_t left = fields;  // cells still to be read, of both halves
    bool a_done = false, b_done = false;
    // A number in the first half must be followed by its comma (the last one's is `split`), in the
    // second by its comma or the line end; blanks before them are allowed.
    while (left >= 2) {
      const char* end_a = ReadPlainCell(a, *out_a);
      const char* end_b = ReadPlainCell(b, *out_b);
      if (end_a == nullptr || end_b == nullptr) return kNotOneCellPerField;
      if (*end_a != ',') [[unlikely]] {
        end_a = SkipBlanks(end_a);
        if (*end_a != ',') return kNotOneCellPerField;
      }
      if (*end_b != ',') {  // the line end, once a row
        end_b = SkipBlanks(end_b);
        if (end_b != end && *end_b != ',') return kNotOneCellPerField;
      }
      out_a += stride;
      ++first_cells;
      ++out_b;
      left -= 2;
      a = end_a + 1;
      b = end_b + 1;
      a_done = end_a == split;
      b_done = end_b == end;
      if (a_done || b_done) break;
    }
    while (!a_done) {  // the rest of the first half
      if (left == 0) return kNotOneCellPerField;
      const char* end_a = ReadPlainCell(a, *out_a);
      if (end_a == nullptr) return kNotOneCellPerField;
      end_a = SkipBlanks(end_a);
      if (*end_a != ',') return kNotOneCellPerField;
      out_a += stride;
      ++first_cells;
      --left;
      a = end_a + 1;
      a_done = end_a == split;
    }
    while (!b_done) {  // the rest of the second half
      if (left == 0) return kNotOneCellPerField;
      const char* end_b = ReadPlainCell(b, *out_b);
      if (end_b == nullptr) return kNotOneCellPerField;
      end_b = SkipBlanks(end_b);
      if (end_b != end && *end_b != ',') return kNotOneCellPerField;
      ++out_b;
      --left;
      b = end_b + 1;
      b_done = end_b == end;
    }
    if (left != 0) return kNotOneCellPerField;
    const auto second_cells = static_cast<std::size_t>(out_b - second_out);
    for (const double* from = second_out; from != out_b; ++from, out_a += stride) *out_a = *from;
    // Next time split where the two halves get as many cells each.
    const auto shift = (static_cast<double>(second_cells) - static_cast<double>(first_cells)) / 2.0 *
                       static_cast<double>(size) / static_cast<double>(fields);
    const double next_hint = static_cast<double>(split - begin) + shift;
    split_hint_ = next_hint <= 0.0 ? 0 : static_cast<std::size_t>(next_hint);
    return fields;
  }

  /// One pass over the characters: a plain decimal followed by a comma or the line end is stored as it
  /// is scanned; any other cell goes through StoreCellFrom. Returns the number of cells, or kHasQuote
  /// when a cell holds a quote (no cell before it has then been read differently from how
  /// ParseQuotedRow reads it: those cells hold no quote and end at their comma either way).
  /// (Not inlined into NextRow: the loop keeps its pointers and constants in registers.)
  [[gnu::noinline]] std::size_t ParseUnquotedRow(const Line& line, RowOut values) {
    const std::size_t fields = header_.fields.size();
    const char* p = line.text.data();
    const char* const end = p + line.text.size();
    for (std::size_t i = 0;; ++i) {
      const char* const cell_start = p;
      while (IsBlank(*p)) ++p;  // stops at the line end (see LineReader)
      const char* after = nullptr;
      if (i < fields) {
        after = ParseCellFast(p, values[i]);
      }
      if (after != nullptr && *after != ',') {
        while (IsBlank(*after)) ++after;
        if (after != end && *after != ',') after = nullptr;
      }
      if (after != nullptr) {
        p = after;
      } else {
        p = StoreCellFrom(line.number, i, cell_start, end, values);
        if (p == nullptr) return kHasQuote;
      }
      if (p == end) return i + 1;
      ++p;  // past the comma
    }
  }

  /// The slow path of ParseUnquotedRow: the cell from `cell_start` to the next comma; returns where it
  /// ends, or nullptr (nothing stored) when it holds a quote.
  [[gnu::noinline]] const char* StoreCellFrom(std::int64_t line_number, std::size_t i, const char* cell_start,
                                              const char* end, RowOut values) {
    const auto length = static_cast<std::size_t>(end - cell_start);
    const void* comma = std::memchr(cell_start, ',', length);
    const char* cell_end = comma != nullptr ? static_cast<const char*>(comma) : end;
    const auto cell_length = static_cast<std::size_t>(cell_end - cell_start);
    if (std::memchr(cell_start, '"', cell_length) != nullptr) return nullptr;
    StoreCell(line_number, i, Trim(std::string_view(cell_start, cell_length)), values);
    return cell_end;
  }

  std::size_t ParseQuotedRow(const Line& line, RowOut values) {
    const CsvLineSplit split = ForEachCsvCell(line.text, [&](const CsvCell& cell) {
      StoreCell(line.number, cell.index, cell.text, values);
    });
    if (split.bad_quote) Fail(file_name_, line.number, "cells with balanced quotes", Quoted(line.text));
    return split.cells;
  }

  /// Cell i of a row: a number, NaN for text in a `(flags)` column, nothing past the fields (where only
  /// an empty cell under an empty trailing header column is allowed).
  void StoreCell(std::int64_t line_number, std::size_t i, std::string_view cell, RowOut values) {
    if (i >= header_.fields.size()) {
      if (i < header_.cells_allowed && !cell.empty()) {
        Fail(file_name_, line_number, "an empty cell under the header's empty last column", Quoted(cell));
      }
      return;
    }
    if (!ParseNumber(cell, values[i])) {
      if (!header_.text_column[i]) {
        Fail(file_name_, line_number, "a number in column " + Quoted(header_.cells_as_written[i]), Quoted(cell));
      }
      values[i] = kNaN;
    }
  }

  void CheckTime(std::int64_t line_number, double time_raw) {
    const std::string& column = header_.cells_as_written[header_.time_column];
    if (!std::isfinite(time_raw)) {
      Fail(file_name_, line_number, "a time in column " + Quoted(column),
           std::isnan(time_raw) ? std::string("an empty cell") : NumberText(time_raw));
    }
    if (have_previous_time_ && time_raw < previous_time_raw_) {
      Fail(file_name_, line_number,
           Quoted(column) + " >= " + NumberText(previous_time_raw_) + " (as on line " +
               std::to_string(previous_time_line_) + "; time does not go back)",
           NumberText(time_raw));
    }
    have_previous_time_ = true;
    previous_time_raw_ = time_raw;
    previous_time_line_ = line_number;
  }

  std::string_view file_name_;
  LineReader lines_;
  Header header_;
  std::map<std::string, std::string> preamble_;
  std::int64_t comment_lines_ = 0;
  std::uint64_t header_bytes_ = 0;
  bool have_previous_time_ = false;
  double previous_time_raw_ = 0.0;
  std::int64_t previous_time_line_ = 0;
  std::optional<std::uint64_t> truncated_at_byte_;
  std::int64_t truncated_line_ = 0;
  std::size_t truncated_cells_ = 0;
  std::vector<double> second_half_;  ///< ParseRowInHalves's cells of the second half
  std::size_t split_hint_ = std::numeric_limits<std::size_t>::max();  ///< where it splits the next row
};

// ------------------------------------------------------------------------------ DShot or PWM commands

struct CommandUnitChoice {
  std::string unit;    ///< "dshot", "pwm_us" or "" (unknown)
  std::string reason;  ///< one line
  bool certain = false;  ///< false when the values fit both, or neither
};

struct ValueRange {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  bool Empty() const { return min > max; }
  void Add(double v) {
    if (std::isnan(v)) return;
    min = std::min(min, v);
    max = std::max(max, v);
  }
};

/// DShot throttle is 48..2047 (0 = stop, 1..47 commands) with idle typically 48 + 3..8 % of 1999, i.e.
/// ~110..210; PWM is a pulse of ~1000..2000 µs. Values below 950 or above 2000 can only be DShot.
CommandUnitChoice CommandUnitFromValues(const ValueRange& range) {
  if (range.Empty()) return {"", "the motor columns hold no values", false};
  const std::string span = NumberText(range.min) + ".." + NumberText(range.max);
  if (range.min < 0.0 || range.max > 2047.0) {
    return {"", "motor values " + span + " fit neither DShot (0..2047) nor PWM (~1000..2000 us)", false};
  }
  if (range.min < 950.0) {
    return {"dshot", "motor values " + span + " go below PWM's ~1000 us floor and stay within DShot's 0..2047",
            true};
  }
  if (range.max > 2000.0) {
    return {"dshot", "motor values " + span + " go above PWM's 2000 us and stay within DShot's 0..2047", true};
  }
  return {"pwm_us",
          "motor values " + span + " lie within PWM's ~1000..2000 us (DShot at high throttle only would too)",
          false};
}

/// From the raw log's header lines when the CSV carries them: a protocol name, or motorOutput low,high
/// (Betaflight blackbox.c blackboxWriteSysinfo: getMotorOutputLow/High, 48+idle..2047 for DShot,
/// minthrottle..maxthrottle for PWM). Numeric protocol indices are not interpreted (they differ between
/// firmware versions).
std::optional<CommandUnitChoice> CommandUnitFromPreamble(const std::map<std::string, std::string>& preamble) {
  for (const char* key : {"motor_pwm_protocol", "fast_pwm_protocol", "motorProtocol"}) {
    const auto it = preamble.find(key);
    if (it == preamble.end()) continue;
    std::string value = it->second;
    std::transform(value.begin(), value.end(), value.begin(), [](unsigned char c) { return std::toupper(c); });
    if (value.find("DSHOT") != std::string::npos || value.find("PROSHOT") != std::string::npos) {
      return CommandUnitChoice{"dshot", std::string("header line ") + key + " is " + it->second, true};
    }
    if (value.find("PWM") != std::string::npos || value.find("SHOT") != std::string::npos) {
      return CommandUnitChoice{"pwm_us", std::string("header line ") + key + " is " + it->second, true};
    }
  }
  const auto it = preamble.find("motorOutput");
  if (it != preamble.end()) {
    double low = 0.0, high = 0.0;
    const std::string& text = it->second;
    const std::size_t comma = text.find(',');
    if (comma != std::string::npos && ParseNumber(Trim(std::string_view(text).substr(0, comma)), low) &&
        ParseNumber(Trim(std::string_view(text).substr(comma + 1)), high) && std::isfinite(low) &&
        std::isfinite(high)) {
      const bool dshot = low < 950.0 || high > 2000.0;
      return CommandUnitChoice{dshot ? "dshot" : "pwm_us",
                               "header line motorOutput is " + text +
                                   (dshot ? " (DShot's 48+idle..2047)" : " (PWM's minthrottle..maxthrottle us)"),
                               true};
    }
  }
  return std::nullopt;
}

std::vector<std::size_t> MotorCommandColumns(const std::vector<std::string>& fields) {
  std::vector<std::size_t> columns;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (MotorCommandIndex(fields[i])) columns.push_back(i);
  }
  return columns;
}

/// The command unit of the motor columns: by a `_dshot` name, the header preamble, or the values.
CommandUnitChoice ChooseCommandUnit(const Header& header, const std::vector<std::size_t>& motor_columns,
                                    const ValueRange& motor_values) {
  if (std::all_of(motor_columns.begin(), motor_columns.end(),
                  [&](std::size_t c) { return header.units[c] == "dshot"; })) {
    return {"dshot", "the motor column names end in _dshot", true};
  }
  if (auto choice = CommandUnitFromPreamble(header.preamble)) return *choice;
  return CommandUnitFromValues(motor_values);
}

/// Writes the chosen unit into the motor columns that have none ("dshot" or "us").
void ApplyCommandUnit(const CommandUnitChoice& choice, const std::vector<std::size_t>& motor_columns,
                      std::vector<std::string>& units) {
  if (choice.unit.empty()) return;
  for (std::size_t c : motor_columns) {
    if (units[c].empty()) units[c] = choice.unit == "dshot" ? "dshot" : "us";
  }
}

void RecordCommandUnit(const CommandUnitChoice& choice, std::string_view file_name, LogSummary& summary) {
  summary.info["motor_command_unit"] = choice.unit.empty() ? "unknown" : choice.unit;
  summary.info["motor_command_unit_reason"] = choice.reason;
  if (!choice.certain) {
    summary.warnings.push_back(std::string(file_name) + ": motor command unit " +
                               (choice.unit.empty() ? std::string("unknown") : choice.unit) + ": " + choice.reason);
  }
}

// ------------------------------------------------------------------------------------ timing and dropouts

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

std::string ShortNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

/// The median interval (computed in the column's own unit, so 1983 us stays 0.001983 s), the rate, and
/// intervals longer than kDropoutIntervalFactor medians.
void RecordTiming(const std::vector<double>& times_raw, double units_per_second, LogSummary& summary) {
  if (times_raw.size() < 2) return;
  std::vector<double> intervals(times_raw.size() - 1);
  for (std::size_t i = 1; i < times_raw.size(); ++i) intervals[i - 1] = times_raw[i] - times_raw[i - 1];
  const double median = Median(intervals);
  summary.info["sample_interval_median_s"] = ShortNumber(median / units_per_second);
  if (median > 0.0) summary.info["sample_rate_hz"] = ShortNumber(1.0 / (median / units_per_second));
  if (median <= 0.0) return;
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    if (intervals[i] > kDropoutIntervalFactor * median) {
      summary.dropouts.push_back({times_raw[i] / units_per_second, intervals[i] / units_per_second});
    }
  }
}

/// Rows read before the columns are reserved for the whole file.
constexpr std::size_t kRowsBeforeReserve = 256;
/// Rows a TopicRows gathers before appending them to the columns.
constexpr std::size_t kRowsPerBatch = 256;

/// The size of a seekable stream from its current position (nullopt for a pipe such as stdin).
std::optional<std::uint64_t> StreamBytes(std::istream& in) {
  const std::istream::pos_type here = in.tellg();
  if (here == std::istream::pos_type(-1)) return std::nullopt;
  in.seekg(0, std::ios::end);
  const std::istream::pos_type end = in.tellg();
  in.seekg(here);
  if (end == std::istream::pos_type(-1) || !in || end < here) {
    in.clear();
    in.seekg(here);
    return std::nullopt;
  }
  return static_cast<std::uint64_t>(end - here);
}

/// StreamBytes, or else the bytes the stream has at hand without waiting (all of an in-memory stream
/// that cannot seek; a lower bound for a pipe, where it only sizes the first reservation).
std::optional<std::uint64_t> StreamBytesOrBuffered(std::istream& in) {
  if (const std::optional<std::uint64_t> bytes = StreamBytes(in)) return bytes;
  const std::streamsize buffered = in.rdbuf() != nullptr ? in.rdbuf()->in_avail() : 0;
  if (buffered <= 0) return std::nullopt;
  return static_cast<std::uint64_t>(buffered);
}

/// A topic's rows appended to its columns: gathered kRowsPerBatch at a time, column by column, and each
/// column's batch then appended in one copy (a row costs one store per cell, not a push_back per cell).
/// Once kRowsBeforeReserve rows are read, the columns are reserved for the rows the rest of the stream
/// will hold at the bytes per row seen so far when its size is known (saves copying them as they grow;
/// bounded by the stream's size, as the rows are); beyond that they grow as vectors do.
class TopicRows {
 public:
  TopicRows(Topic& topic, std::size_t fields, std::optional<std::uint64_t> stream_bytes)
      : topic_(topic), stream_bytes_(stream_bytes), batch_((fields + 1) * kRowsPerBatch) {
    topic_.columns.resize(fields);
  }

  /// Where the parser puts the next row: the batch, a column (then time_s) after the other.
  RowOut Slot() { return RowOut{batch_.data() + batched_, kRowsPerBatch}; }

  /// The row just put in Slot() is complete; `time_s` is its time.
  void Append(double time_s, const BlackboxCsvParser& parser) {
    batch_[topic_.columns.size() * kRowsPerBatch + batched_] = time_s;
    if (++batched_ == kRowsPerBatch) Flush(&parser);
  }

  /// Appends the rows still gathered.
  void Finish() { Flush(nullptr); }

 private:
  void Flush(const BlackboxCsvParser* parser) {
    const std::size_t rows = topic_.time_s.size();
    if (parser != nullptr && stream_bytes_ && rows + batched_ == kRowsBeforeReserve) {
      Reserve(EstimatedRows(rows + batched_, *parser));
    }
    const std::size_t fields = topic_.columns.size();
    for (std::size_t c = 0; c <= fields; ++c) {
      std::vector<double>& column = c < fields ? topic_.columns[c] : topic_.time_s;
      const double* const batch = batch_.data() + c * kRowsPerBatch;
      column.insert(column.end(), batch, batch + batched_);
    }
    batched_ = 0;
  }

  /// The rows of the whole stream at the bytes per row (header excluded) read so far, 5 % more.
  std::size_t EstimatedRows(std::size_t rows_read, const BlackboxCsvParser& parser) const {
    const std::uint64_t header = parser.header_bytes();
    if (parser.bytes_consumed() <= header || *stream_bytes_ <= parser.bytes_consumed()) return 0;
    const double rows_per_byte =
        static_cast<double>(rows_read) / static_cast<double>(parser.bytes_consumed() - header);
    return static_cast<std::size_t>(1.05 * rows_per_byte * static_cast<double>(*stream_bytes_ - header)) + 16;
  }

  void Reserve(std::size_t rows) {
    topic_.time_s.reserve(rows);
    for (std::vector<double>& column : topic_.columns) column.reserve(rows);
  }

  Topic& topic_;
  std::optional<std::uint64_t> stream_bytes_;
  std::vector<double> batch_;  ///< kRowsPerBatch rows of each column, then of time_s
  std::size_t batched_ = 0;
};

TopicInfo TopicInfoFromHeader(const Header& header) {
  TopicInfo info;
  info.name = "blackbox";
  info.fields = header.fields;
  info.units = header.units;
  return info;
}

// ------------------------------------------------------------------------ finding motor columns by name

struct SpeedFamily {
  std::string_view label;  ///< for the notes
  std::string unit;        ///< BlackboxMotorColumns::speed_unit
  std::string note;
  std::optional<int> (*index_of)(std::string_view name);
};

const std::vector<SpeedFamily>& SpeedFamiliesByPreference() {
  static const std::vector<SpeedFamily> families = {
      {"omegaUnfiltered[i]", "rad_s",
       "speed from omegaUnfiltered[i]: INDIflight's rotor speed from the eRPM telemetry in rad/s, unfiltered",
       [](std::string_view n) { return BracketIndex(n, "omegaUnfiltered"); }},
      {"omegaN_rad_s", "rad_s", "speed from omegaN_rad_s: rotor speed in rad/s (by the name's suffix)",
       [](std::string_view n) { return NumberedIndex(n, "omega", "_rad_s"); }},
      {"eRPM[i]", "erpm_div100",
       "speed from eRPM[i]: Betaflight's bidirectional-DShot telemetry, unfiltered, logged as eRPM/100 "
       "(blackbox.c loadMainState: erpm[i] = getDshotErpm(i); dshot.c ERPM_PER_LSB 100); rad/s = "
       "eRPM[i]*100*2pi/60/(motor_poles/2), see BlackboxErpmFieldToRadPerSecond",
       [](std::string_view n) { return BracketIndex(n, "eRPM"); }},
      {"rpm", "rpm", "speed from rpm columns (rpm[i], motorN_rpm, omegaN_rpm)",
       [](std::string_view n) -> std::optional<int> {
         if (auto i = BracketIndex(n, "rpm")) return i;
         if (auto i = NumberedIndex(n, "motor", "_rpm")) return i;
         return NumberedIndex(n, "omega", "_rpm");
       }},
      {"omega[i]", "rad_s",
       "speed from omega[i]: INDIflight's onboard-filtered rotor speed in rad/s (no unfiltered speed in the "
       "log; the filter adds lag)",
       [](std::string_view n) { return BracketIndex(n, "omega"); }},
  };
  return families;
}

/// Column names by motor index, sorted by index.
std::vector<std::string> NamesByIndex(const std::map<int, std::string>& by_index) {
  std::vector<std::string> names;
  for (const auto& [index, name] : by_index) names.push_back(name);
  return names;
}

std::string CommandUnitFromColumns(const TopicInfo& info, const std::map<int, std::size_t>& columns,
                                   std::string& why) {
  std::set<std::string> units;
  for (const auto& [index, column] : columns) units.insert(column < info.units.size() ? info.units[column] : "");
  if (units.size() == 1 && (*units.begin() == "dshot" || *units.begin() == "us")) {
    const bool dshot = *units.begin() == "dshot";
    const std::string& name = info.fields[columns.begin()->second];
    why = EndsWith(name, "_dshot") ? "the command column names end in _dshot"
                                   : "the reader gave the command columns the unit " + *units.begin();
    return dshot ? "dshot" : "pwm_us";
  }
  const auto named_pwm = [&](const auto& column) {
    const std::string& name = info.fields[column.second];
    return EndsWith(name, "_us") || EndsWith(name, "_pwm");
  };
  if (std::all_of(columns.begin(), columns.end(), named_pwm)) {
    why = "the command column names end in _us/_pwm";
    return "pwm_us";
  }
  return "";
}

}  // namespace

// ===================================================================================== public functions

bool LooksLikeBlackboxCsv(std::string_view first_line) {
  if (first_line.substr(0, 3) == "\xEF\xBB\xBF") first_line.remove_prefix(3);
  const std::size_t line_end = first_line.find_first_of("\r\n");
  if (line_end != std::string_view::npos) first_line = first_line.substr(0, line_end);
  if (first_line.substr(0, 18) == "H Product:Blackbox") return true;
  const std::vector<std::string> cells = SplitCsvCells(first_line);
  if (cells.size() == 2 && cells[0] == "Product" && cells[1].find("Blackbox") != std::string::npos) return true;
  bool loop_iteration = false, blackbox_time = false, extract_time = false, motor = false;
  for (const std::string& cell : cells) {
    const auto [name, unit] = SplitNameAndUnit(cell);
    loop_iteration |= name == "loopIteration";
    blackbox_time |= name == "time" && TimeColumnOf(name, unit).priority > 0;
    extract_time |= name == "time_s" || name == "time_us";
    motor |= MotorCommandIndex(name).has_value();
  }
  return (loop_iteration && (blackbox_time || extract_time)) || ((extract_time || blackbox_time) && motor);
}

LogSummary ReadBlackboxCsvSummary(std::istream& in, std::string_view file_name) {
  BlackboxCsvParser parser(in, file_name);
  const Header& header = parser.header();
  const std::vector<std::size_t> motor_columns = MotorCommandColumns(header.fields);
  std::vector<double> row;
  std::vector<double> times_raw;
  ValueRange motor_values;
  double time_raw = 0.0;
  while (parser.NextRow(row, time_raw)) {
    times_raw.push_back(time_raw);
    for (std::size_t c : motor_columns) motor_values.Add(row[c]);
  }

  LogSummary summary;
  summary.format = "blackbox-csv";
  summary.info = header.preamble;
  TopicInfo topic = TopicInfoFromHeader(header);
  if (!motor_columns.empty()) {
    const CommandUnitChoice choice = ChooseCommandUnit(header, motor_columns, motor_values);
    ApplyCommandUnit(choice, motor_columns, topic.units);
    RecordCommandUnit(choice, file_name, summary);
  }
  topic.rows = static_cast<std::int64_t>(times_raw.size());
  if (!times_raw.empty()) {
    topic.first_time_s = times_raw.front() / header.time_units_per_second;
    topic.last_time_s = times_raw.back() / header.time_units_per_second;
  }
  summary.start_time_s = topic.first_time_s;
  summary.end_time_s = topic.last_time_s;
  summary.topics.push_back(std::move(topic));
  summary.info["time_column"] = header.cells_as_written[header.time_column];
  RecordTiming(times_raw, header.time_units_per_second, summary);
  if (parser.comment_lines() > 0) summary.info["comment_lines_skipped"] = std::to_string(parser.comment_lines());
  summary.truncated_at_byte = parser.truncated_at_byte();
  for (std::string& warning : parser.Warnings()) summary.warnings.push_back(std::move(warning));
  return summary;
}

Topic ReadBlackboxCsvTopic(std::istream& in, std::string_view file_name) {
  const std::optional<std::uint64_t> stream_bytes = StreamBytesOrBuffered(in);  // before the parser reads
  BlackboxCsvParser parser(in, file_name);
  const Header& header = parser.header();
  Topic topic;
  topic.info = TopicInfoFromHeader(header);
  TopicRows rows(topic, header.fields.size(), stream_bytes);
  double time_raw = 0.0;
  while (parser.NextRow(rows.Slot(), time_raw)) rows.Append(time_raw / header.time_units_per_second, parser);
  rows.Finish();
  const std::vector<std::size_t> motor_columns = MotorCommandColumns(header.fields);
  ValueRange motor_values;
  for (std::size_t c : motor_columns) {
    for (double v : topic.columns[c]) motor_values.Add(v);
  }
  if (!motor_columns.empty()) {
    ApplyCommandUnit(ChooseCommandUnit(header, motor_columns, motor_values), motor_columns, topic.info.units);
  }
  topic.info.rows = static_cast<std::int64_t>(topic.time_s.size());
  if (!topic.time_s.empty()) {
    topic.info.first_time_s = topic.time_s.front();
    topic.info.last_time_s = topic.time_s.back();
  }
  return topic;
}

BlackboxMotorColumns FindBlackboxMotorColumns(const TopicInfo& info, const Topic* optional_for_values) {
  BlackboxMotorColumns found;
  std::map<int, std::size_t> command_columns;
  for (std::size_t c = 0; c < info.fields.size(); ++c) {
    if (auto index = MotorCommandIndex(info.fields[c])) command_columns.emplace(*index, c);
  }
  std::map<int, std::string> command_names;
  for (const auto& [index, column] : command_columns) command_names.emplace(index, info.fields[column]);
  found.command = NamesByIndex(command_names);
  if (found.command.empty()) found.notes.push_back("no motor command columns (motor[i], motorN_dshot)");

  // Speeds: the first family by preference that the log has.
  std::vector<std::string_view> also_present;
  for (const SpeedFamily& family : SpeedFamiliesByPreference()) {
    std::map<int, std::string> by_index;
    for (const std::string& field : info.fields) {
      if (auto index = family.index_of(field)) by_index.emplace(*index, field);
    }
    if (by_index.empty()) continue;
    if (found.speed.empty()) {
      found.speed = NamesByIndex(by_index);
      found.speed_unit = family.unit;
      found.notes.push_back(family.note);
      std::set<int> speed_indices, command_indices;
      for (const auto& entry : by_index) speed_indices.insert(entry.first);
      for (const auto& entry : command_names) command_indices.insert(entry.first);
      if (!command_indices.empty() && speed_indices != command_indices) {
        found.notes.push_back("the speed columns' motor indices differ from the command columns'");
      }
    } else {
      also_present.push_back(family.label);
    }
  }
  for (std::string_view label : also_present) {
    found.notes.push_back("also in the log, not used: " + std::string(label));
  }
  if (found.speed.empty()) {
    const bool has_debug = std::any_of(info.fields.begin(), info.fields.end(),
                                       [](const std::string& f) { return BracketIndex(f, "debug").has_value(); });
    found.notes.push_back(has_debug ? "no rotor speed columns; debug[0..3] hold eRPM/100 only when debug_mode is "
                                      "DSHOT_RPM_TELEMETRY, which the CSV does not say: not used"
                                    : "no rotor speed columns");
  }

  // The command unit: the columns' unit or names, else their values.
  if (command_columns.empty()) return found;
  std::string why;
  found.command_unit = CommandUnitFromColumns(info, command_columns, why);
  if (!found.command_unit.empty()) {
    found.notes.push_back("commands are " + found.command_unit + ": " + why);
    return found;
  }
  if (optional_for_values == nullptr) {
    found.notes.push_back("command unit unknown: no unit on the columns and no values given");
    return found;
  }
  ValueRange range;
  for (const std::string& name : found.command) {
    if (const std::vector<double>* column = optional_for_values->Column(name)) {
      for (double v : *column) range.Add(v);
    }
  }
  const CommandUnitChoice choice = CommandUnitFromValues(range);
  found.command_unit = choice.unit;
  found.notes.push_back("commands are " + (choice.unit.empty() ? std::string("of unknown unit") : choice.unit) +
                        ": " + choice.reason);
  return found;
}

double BlackboxErpmFieldToRadPerSecond(double erpm_div100, int motor_pole_count) {
  constexpr double kTwoPi = 6.283185307179586;
  const double pole_pairs = motor_pole_count / 2.0;
  return erpm_div100 * 100.0 * kTwoPi / 60.0 / pole_pairs;
}

}  // namespace quadtune::logs
