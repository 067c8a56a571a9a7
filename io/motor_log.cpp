#include "io/motor_log.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <numbers>
#include <tuple>
#include <utility>

#include "core/format.hpp"
#include "io/logs/csv_cells.hpp"
#include "io/input_error.hpp"
#include "io/log_motors.hpp"
#include "io/logs/blackbox_csv.hpp"
#include "io/logs/log_file.hpp"
#include "io/number_text.hpp"

namespace quadtune {
namespace {

// One column's values, nullopt for an empty cell: 8 bytes and a bit a value (std::optional<double> took 16).
class OptionalColumn {
 public:
  void Reserve(std::size_t n) {
    values_.reserve(n);
    present_.reserve(n);
  }
  void push_back(std::optional<double> v) {
    values_.push_back(v.value_or(0.0));
    present_.push_back(v.has_value());
  }
  void ResetBack() { present_.back() = false; }
  [[nodiscard]] std::size_t size() const { return values_.size(); }
  std::optional<double> operator[](std::size_t i) const {
    return present_[i] ? std::optional<double>(values_[i]) : std::nullopt;
  }

 private:
  std::vector<double> values_;
  std::vector<bool> present_;
};

// A motor log is read whole (its columns are chosen by their values too), so it is capped
// (MotorLogRequest::max_log_bytes): /dev/zero or a runaway file is refused instead of by std::bad_alloc.
static_assert(kMaxMotorLogBytes < (std::size_t{1} << 32), "Row keeps 32-bit offsets");

// One data line: where it is in Table::text and its line number. Cells are split when asked for, so
// that memory stays near the file's size (a vector of strings per row took 8× the file).
struct Row {
  int line = 0;
  std::uint32_t begin = 0, end = 0;
};

struct Table {
  std::filesystem::path path;
  int header_line = 0;
  std::vector<std::string> header;
  std::string text;  ///< the whole file (without a byte-order mark)
  std::vector<Row> rows;

  /// Cell `column` of `row` ("" beyond the cells it has), trimmed and unquoted (CsvCellText).
  std::string CellText(const Row& row, std::size_t column) const;
};

std::string Trim(std::string_view text) { return std::string(TrimCsvBlanks(text)); }

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string Table::CellText(const Row& row, std::size_t column) const {
  const std::string_view line(text.data() + row.begin, row.end - row.begin);
  std::string cell_text;
  bool found = false;
  (void)ForEachCsvCell(line, [&](const CsvCell& cell) {
    if (cell.index == column) cell_text = CsvCellText(cell), found = true;
  });
  return found ? cell_text : std::string();
}

// "512 MiB", "97.66 KiB", "100 bytes".
std::string SizeText(std::size_t bytes) {
  if (bytes >= (std::size_t{1} << 20)) return Format("%.4g MiB", static_cast<double>(bytes) / 1048576.0);
  if (bytes >= 1024) return Format("%.4g KiB", static_cast<double>(bytes) / 1024.0);
  return std::to_string(bytes) + " bytes";
}

// The file's bytes, refused as soon as a block shows binary data or the total passes `max_bytes`.
std::string ReadText(const std::filesystem::path& path, std::size_t max_bytes) {
  max_bytes = std::min(max_bytes, kMaxMotorLogBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MakeInputError(path, 0, "", "a readable log file", "a file that cannot be opened");
  std::string text;
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec) text.reserve(static_cast<std::size_t>(std::min<std::uintmax_t>(size, max_bytes)));
  std::string block(std::size_t{1} << 16, '\0');
  while (in.read(block.data(), static_cast<std::streamsize>(block.size())) || in.gcount() > 0) {
    const std::size_t n = static_cast<std::size_t>(in.gcount());
    if (std::string_view(block.data(), n).find('\0') != std::string_view::npos) {
      throw MakeInputError(path, 0, "", "a text CSV file", "binary data (a raw blackbox .BFL? decode it to CSV first)");
    }
    if (text.size() + n > max_bytes) {
      throw MakeInputError(path, 0, "", "a motor log CSV of at most " + SizeText(max_bytes) + " (cut it to the steps to fit)",
                           "more than that");
    }
    text.append(block.data(), n);
  }
  return text;
}

Table ReadTable(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw MakeInputError(path, 0, "", "an existing log file", "no such file");
  if (std::filesystem::is_directory(path, ec)) throw MakeInputError(path, 0, "", "a log file (CSV)", "a folder");
  Table table;
  table.path = path;
  table.text = ReadText(path, max_bytes);
  const std::string& text = table.text;
  if (text.starts_with("\xEF\xBB\xBF")) table.text.erase(0, 3);  // UTF-8 byte-order mark (Tyto exports)
  std::size_t pos = 0;
  for (int number = 1; pos < text.size() || pos == 0; ++number) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line(text.data() + pos, end - pos);
    const Row row{number, static_cast<std::uint32_t>(pos), static_cast<std::uint32_t>(end)};
    pos = end + 1;
    const std::string_view trimmed = TrimCsvBlanks(line);
    if (trimmed.empty() || trimmed.front() == '#') {
      if (pos > text.size()) break;
      continue;
    }
    if (table.header.empty()) {
      // A header names the columns in a few KiB; a longer first line is no header (and each copy of it
      // for the column matching would cost the file's size again).
      constexpr std::size_t kMaxHeaderBytes = std::size_t{64} << 10;
      if (line.size() > kMaxHeaderBytes) {
        throw MakeInputError(path, number, "", "a header line naming the columns, at most " + SizeText(kMaxHeaderBytes),
                             "a line of " + SizeText(line.size()) + " (" + Quoted(line) + ")");
      }
      bool bad_quote = false;
      table.header = SplitCsvCells(line, &bad_quote);
      if (bad_quote) {
        throw MakeInputError(path, number, "", "a header with balanced quotes (\"a, b\" is one cell, \"\" a quote)",
                             Quoted(line));
      }
      table.header_line = number;
    } else {
      // Cells beyond the header's must be empty (a trailing comma); missing cells are empty.
      std::size_t first_extra = 0;
      std::string extra_text;
      const CsvLineSplit split = ForEachCsvCell(line, [&](const CsvCell& cell) {
        if (cell.index >= table.header.size() && !cell.text.empty() && first_extra == 0) {
          first_extra = cell.index + 1;
          extra_text = CsvCellText(cell);
        }
      });
      if (split.bad_quote) {
        throw MakeInputError(path, number, "", "cells with balanced quotes (\"a, b\" is one cell, \"\" a quote)",
                             Quoted(line));
      }
      if (first_extra != 0) {
        throw MakeInputError(path, number, "", "at most " + std::to_string(table.header.size()) + " cells as in the header",
                             std::to_string(split.cells) + " (cell " + std::to_string(first_extra) + " is " +
                                 Quoted(extra_text) + ")");
      }
      table.rows.push_back(row);
    }
    if (pos > text.size()) break;
  }
  if (table.header.empty()) throw MakeInputError(path, 1, "", "a header line naming the columns", "an empty file");
  return table;
}

std::string ColumnList(const Table& t) {
  std::string list;
  for (const std::string& name : t.header) {
    if (name.empty()) continue;
    if (!list.empty()) list += ", ";
    list += Quoted(name, 48);
  }
  return list;
}

// The header without its unit: "Motor Optical Speed (rad/s)" → "motor optical speed".
std::string BareName(const std::string& name) {
  std::string bare = name;
  const std::size_t paren = bare.find_last_of("([");
  if (paren != std::string::npos && paren > 0) bare = bare.substr(0, paren);
  return Lower(Trim(bare));
}

int FindColumn(const Table& t, const std::string& wanted, const std::string& option) {
  // A name written twice is ambiguous: which of the two is meant is not for the reader to guess.
  std::vector<int> exact;
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    if (t.header[c] == wanted) exact.push_back(static_cast<int>(c));
  }
  if (exact.size() == 1) return exact[0];
  if (exact.size() > 1) {
    throw MakeInputError(t.path, t.header_line, option + " " + Quoted(wanted, 48), "the column once in the header",
                         "it is columns " + std::to_string(exact[0] + 1) + " and " + std::to_string(exact[1] + 1));
  }
  std::vector<int> loose;
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    if (t.header[c].empty()) continue;
    if (Lower(t.header[c]) == Lower(wanted) || BareName(t.header[c]) == Lower(Trim(wanted))) loose.push_back(static_cast<int>(c));
  }
  if (loose.size() == 1) return loose[0];
  if (loose.size() > 1) {
    throw MakeInputError(t.path, t.header_line, option + " " + Quoted(wanted), "one column of that name",
                         "several: " + Quoted(t.header[loose[0]], 48) + " and " + Quoted(t.header[loose[1]], 48));
  }
  throw MakeInputError(t.path, t.header_line, option + " " + Quoted(wanted, 48), "a column of the header",
                       "no such column; the columns are " + ColumnList(t));
}

// The unit written in a header: the text in its last parentheses or brackets, or a known suffix.
std::string HeaderUnit(const std::string& name) {
  std::string lower = Lower(name);
  // µ (U+00B5) and μ (U+03BC) as "u".
  for (const char* micro : {"\xC2\xB5", "\xCE\xBC"}) {
    for (std::size_t at; (at = lower.find(micro)) != std::string::npos;) lower.replace(at, 2, "u");
  }
  const std::size_t open = lower.find_last_of("([");
  const std::size_t close = lower.find_last_of(")]");
  if (open != std::string::npos && close != std::string::npos && close > open) {
    return Trim(lower.substr(open + 1, close - open - 1));
  }
  for (const char* suffix : {"_rad_s", "_rad/s", "_erpm", "_rpm", "_us", "_ms", "_s"}) {
    if (lower.ends_with(suffix)) return std::string(suffix + 1);
  }
  return "";
}

std::string TimeUnitFromHeader(const std::string& unit) {
  if (unit == "s" || unit == "sec") return "s";
  if (unit == "ms") return "ms";
  if (unit == "us") return "us";
  return "";
}

std::string SpeedUnitFromHeader(const std::string& unit) {
  if (unit == "rad/s" || unit == "rad_s") return "rad_s";
  if (unit == "rpm") return "rpm";
  if (unit == "erpm") return "erpm";
  return "";
}

double TimeScale(const std::string& unit) { return unit == "ms" ? 1e-3 : unit == "us" ? 1e-6 : 1.0; }

bool SpeedLike(const std::string& name) {
  const std::string lower = Lower(name);
  for (const char* word : {"speed", "rpm", "omega", "rad/s", "rad_s"}) {
    if (lower.find(word) != std::string::npos) return true;
  }
  return false;
}

// Values of one column: nullopt for an empty cell; InputError for anything else that is no number.
std::optional<double> Cell(const Table& t, const Row& row, int column) {
  const std::string text = t.CellText(row, static_cast<std::size_t>(column));
  if (text.empty()) return std::nullopt;
  const std::optional<double> value = ParseNumber(text);
  if (!value) {
    throw MakeCellError(t.path, row.line, column + 1, "column " + Quoted(t.header[column], 48), "a number",
                        Quoted(text));
  }
  return value;
}

bool AllZero(const Table& t, int column) {
  bool any = false;
  for (const Row& row : t.rows) {
    const std::string text = t.CellText(row, static_cast<std::size_t>(column));
    if (text.empty()) continue;
    const std::optional<double> v = ParseNumber(text);
    if (!v) return false;
    any = true;
    if (*v != 0.0) return false;
  }
  return any;
}

[[noreturn]] void ThrowAllZero(const Table& t, int column, const std::string& option, const std::vector<int>& chosen) {
  std::string hint = "no other speed-like column has non-zero values";
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    const int ci = static_cast<int>(c);
    if (ci == column || std::find(chosen.begin(), chosen.end(), ci) != chosen.end()) continue;
    if (!SpeedLike(t.header[c]) || AllZero(t, ci)) continue;
    bool numeric = false;
    for (const Row& row : t.rows) numeric |= ParseNumber(t.CellText(row, c)).has_value();
    if (!numeric) continue;
    hint = "did you mean " + Quoted(t.header[c], 60) + "?";
    break;
  }
  throw InputError(t.path.string() + ":" + std::to_string(t.header_line) + ": column " + Quoted(t.header[column], 60) +
                   " (" + option + ") is all zero: the classic wrong-column mistake; " + hint);
}

bool IsRcbenchmark(const Table& t, int* time, int* command, int* optical, int* electrical) {
  *time = *command = *optical = *electrical = -1;
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    const std::string lower = Lower(t.header[c]);
    const int ci = static_cast<int>(c);
    if (lower == "time (s)" && *time < 0) *time = ci;
    if (lower.starts_with("esc signal") && *command < 0) *command = ci;
    if (lower.starts_with("motor optical speed") && *optical < 0) *optical = ci;
    if (lower.starts_with("motor electrical speed") && *electrical < 0) *electrical = ci;
  }
  return *time >= 0 && *command >= 0 && (*optical >= 0 || *electrical >= 0);
}

void CheckUnit(const std::string& option, const std::string& value, std::initializer_list<const char*> allowed) {
  if (value.empty()) return;
  std::string list;
  for (const char* a : allowed) {
    if (value == a) return;
    list += (list.empty() ? "" : "|") + std::string(a);
  }
  throw UsageError(option + ": expected " + list + ", found " + Quoted(value));
}

// A column in two roles (--speed naming the time column, one column as command and speed) would fit the
// log against itself.
void CheckOneRolePerColumn(const Table& t, int time, const std::vector<int>& commands, const std::vector<int>& speeds) {
  std::vector<std::pair<int, std::string>> roles = {{time, "--time"}};
  for (std::size_t m = 0; m < commands.size(); ++m) {
    const std::string motor = commands.size() > 1 ? " (motor " + std::to_string(m) + ")" : "";
    roles.emplace_back(commands[m], "--command" + motor);
    roles.emplace_back(speeds[m], "--speed" + motor);
  }
  for (std::size_t a = 0; a < roles.size(); ++a) {
    for (std::size_t b = a + 1; b < roles.size(); ++b) {
      if (roles[a].first != roles[b].first) continue;
      throw UsageError("column " + Quoted(t.header[roles[a].first], 48) + ": expected a column in one role only, found it as " +
                       roles[a].second + " and as " + roles[b].second);
    }
  }
}

}  // namespace

double CommandUnitsPerThrottle(const std::string& unit) {
  return unit == "pwm_us" ? 1000.0 : unit == "dshot" ? 1999.0 : 1.0;
}

double ThrottleFromCommand(double value, const std::string& unit, bool* driven) {
  *driven = true;
  if (unit == "pwm_us") return (value - 1000.0) / 1000.0;
  if (unit == "dshot") {
    if (value < 48.0) {  // 0 = disarmed; 1..47 are special commands (beeps, settings), no throttle
      *driven = false;
      return 0.0;
    }
    return (value - 48.0) / 1999.0;
  }
  return value;
}

std::string ThrottleMappingText(const std::string& unit) {
  if (unit == "pwm_us") return "throttle = (PWM us - 1000) / 1000";
  if (unit == "dshot") return "throttle = (DShot - 48) / 1999; DShot 0 = disarmed";
  return "throttle = command (normalised 0..1)";
}

std::string RotorSpeedBeyondLimit(double logged, const std::string& unit, double to_rad_s) {
  if (std::fabs(logged * to_rad_s) <= kMaxRotorSpeedRadS) return "";
  const std::string limit = Format("%g", kMaxRotorSpeedRadS);
  return "expected a rotor speed within +-" +
         (unit == "rad_s" ? limit + " rad/s" : Format("%g", kMaxRotorSpeedRadS / to_rad_s) + " " + unit + " (" + limit + " rad/s)") +
         ", found " + ShortestText(logged);
}

std::string ThrottleBeyondLimit(double logged, const std::string& command_unit) {
  bool driven = true;
  const double throttle = ThrottleFromCommand(logged, command_unit, &driven);
  if (throttle >= kMinThrottle && throttle <= kMaxThrottle) return "";
  return "expected a command whose throttle (" + ThrottleMappingText(command_unit) + ") is within [" +
         Format("%g, %g", kMinThrottle, kMaxThrottle) + "], found " + ShortestText(logged) + " (throttle " +
         Format("%g", throttle) + ")";
}

void CheckMotorPoles(int poles) {
  if (poles != 0 && (poles < 2 || poles % 2 != 0)) {
    throw UsageError("--poles: expected an even number of magnets >= 2 (e.g. 14), found " + std::to_string(poles));
  }
}

namespace {

/// A blackbox CSV's time, motor and rotor-speed columns filled into `request` where it names none.
MotorLogRequest WithBlackboxColumns(const std::filesystem::path& path, MotorLogRequest request,
                                    std::vector<std::string>& notes) {
  std::ifstream in(path, std::ios::binary);
  const logs::LogSummary summary = logs::ReadBlackboxCsvSummary(in, path.string());
  const logs::TopicInfo& info = summary.topics.front();
  const logs::BlackboxMotorColumns columns = logs::FindBlackboxMotorColumns(info, nullptr);
  const auto has = [&](const std::string& name) {
    return std::find(info.fields.begin(), info.fields.end(), name) != info.fields.end();
  };
  if (request.time_column.empty()) request.time_column = has("time_s") ? "time_s" : has("time_us") ? "time_us" : "time (us)";
  if (request.command_columns.empty()) request.command_columns = columns.command;
  if (request.speed_columns.empty()) request.speed_columns = columns.speed;
  if (request.command_unit.empty() && !columns.command_unit.empty()) request.command_unit = columns.command_unit;
  if (request.speed_unit.empty() && columns.speed_unit == "erpm_div100") request.speed_unit = "erpm100";
  if (request.speed_unit.empty() && !columns.speed_unit.empty()) request.speed_unit = columns.speed_unit;
  for (const std::string& note : columns.notes) notes.push_back("blackbox: " + note);
  return request;
}

// The units and the window of a request, checked before the file is read.
void CheckRequest(const MotorLogRequest& request) {
  CheckUnit("--time-unit", request.time_unit, {"s", "ms", "us"});
  CheckUnit("--command-unit", request.command_unit, {"pwm_us", "dshot", "normalized"});
  CheckUnit("--speed-unit", request.speed_unit, {"rpm", "rad_s", "erpm", "erpm100"});
  if (!request.command_columns.empty() && !request.speed_columns.empty() &&
      request.command_columns.size() != request.speed_columns.size()) {
    throw UsageError("--command and --speed: expected one speed column per command column, found " +
                     std::to_string(request.command_columns.size()) + " and " +
                     std::to_string(request.speed_columns.size()));
  }
  if (request.start_s && request.end_s && !(*request.start_s < *request.end_s)) {
    throw UsageError("--start/--end: expected start < end, found " + ShortestText(*request.start_s) + " and " +
                     ShortestText(*request.end_s));
  }
}

// Which column is the time and which are each motor's command and speed.
struct ColumnRoles {
  int time = -1;
  std::vector<int> commands, speeds;
};

// The log's kind (blackbox CSV, RCbenchmark/Tyto export, any CSV with named columns) and its columns' roles;
// sets log.format and adds what was chosen without being asked to log.notes.
ColumnRoles ChooseColumns(const std::filesystem::path& path, const Table& t, const MotorLogRequest& request,
                          bool blackbox, MotorLog& log) {
  ColumnRoles roles;
  int rc_time, rc_command, rc_optical, rc_electrical;
  const bool rcbenchmark = IsRcbenchmark(t, &rc_time, &rc_command, &rc_optical, &rc_electrical);
  if (request.format == "rcbenchmark" && !rcbenchmark) {
    throw MakeInputError(path, t.header_line, "",
                         "an RCbenchmark/Tyto export (columns 'Time (s)', 'ESC signal', 'Motor Optical Speed (...)')",
                         "the columns " + ColumnList(t));
  }
  if (blackbox) {
    log.format = "blackbox-csv";
    if (request.command_columns.empty() || request.speed_columns.empty()) {
      throw MakeInputError(path, t.header_line, "", "a blackbox CSV with motor[i] and eRPM[i] (or omega) columns",
                           "the columns " + ColumnList(t));
    }
  } else if (request.format == "csv" || (request.format == "auto" && !rcbenchmark)) {
    log.format = "csv";
    if (request.time_column.empty() || request.command_columns.empty() || request.speed_columns.empty()) {
      if (request.format == "auto") {
        throw MakeInputError(path, t.header_line, "",
                             "an RCbenchmark/Tyto export, or --time, --command and --speed naming columns of any CSV",
                             "no such export; the columns are " + ColumnList(t));
      }
      throw UsageError("--format csv: expected --time, --command and --speed naming the columns");
    }
  } else {
    log.format = "rcbenchmark";
    roles.time = rc_time;
    roles.commands = {rc_command};
  }
  if (!request.time_column.empty()) roles.time = FindColumn(t, request.time_column, "--time");
  if (!request.command_columns.empty()) {
    roles.commands.clear();
    for (const std::string& c : request.command_columns) roles.commands.push_back(FindColumn(t, c, "--command"));
  }
  if (!request.speed_columns.empty()) {
    for (const std::string& c : request.speed_columns) roles.speeds.push_back(FindColumn(t, c, "--speed"));
  } else {
    // RCbenchmark: the optical sensor unless it is all zero (SO_V5's electrical column is all zero).
    const bool optical_zero = rc_optical < 0 || AllZero(t, rc_optical);
    const bool electrical_zero = rc_electrical < 0 || AllZero(t, rc_electrical);
    int chosen = rc_optical >= 0 ? rc_optical : rc_electrical;
    if (optical_zero && !electrical_zero) {
      chosen = rc_electrical;
      log.notes.push_back("speed: " + t.header[chosen] + " (the optical speed column is all zero)");
    }
    roles.speeds = {chosen};
  }
  if (roles.commands.size() != roles.speeds.size()) {
    throw UsageError("--command and --speed: expected one speed column per command column, found " +
                     std::to_string(roles.commands.size()) + " and " + std::to_string(roles.speeds.size()));
  }
  CheckOneRolePerColumn(t, roles.time, roles.commands, roles.speeds);
  if (request.motor) {
    if (*request.motor < 0 || *request.motor >= static_cast<int>(roles.commands.size())) {
      throw UsageError("--motor: expected an index 0.." + std::to_string(roles.commands.size() - 1) +
                       " into the command/speed columns, found " + std::to_string(*request.motor));
    }
    roles.commands = {roles.commands[*request.motor]};
    roles.speeds = {roles.speeds[*request.motor]};
  }
  for (std::size_t m = 0; m < roles.speeds.size(); ++m) {
    if (AllZero(t, roles.speeds[m])) ThrowAllZero(t, roles.speeds[m], "--speed", roles.speeds);
  }
  return roles;
}

// The time and speed units: given, else from the header, else assumed (and said so).
void ChooseTimeAndSpeedUnits(const Table& t, const ColumnRoles& roles, const MotorLogRequest& request, MotorLog& log) {
  log.time_unit = request.time_unit;
  if (log.time_unit.empty()) {
    log.time_unit = TimeUnitFromHeader(HeaderUnit(t.header[roles.time]));
    if (log.time_unit.empty()) {
      log.time_unit = "s";
      log.notes.push_back("time unit: none in the header " + Quoted(t.header[roles.time]) + ", assumed s (--time-unit)");
    }
  }
  log.speed_unit = request.speed_unit;
  if (log.speed_unit.empty()) {
    std::string unit;
    for (const int s : roles.speeds) {
      const std::string u = SpeedUnitFromHeader(HeaderUnit(t.header[s]));
      if (!u.empty() && !unit.empty() && u != unit) {
        throw UsageError("--speed: the speed columns carry different units (" + unit + ", " + u +
                         "); pass --speed-unit");
      }
      if (!u.empty()) unit = u;
    }
    log.speed_unit = unit.empty() ? "rad_s" : unit;
    if (unit.empty()) {
      log.notes.push_back("speed unit: none in the header " + Quoted(t.header[roles.speeds[0]]) +
                          ", assumed rad/s (--speed-unit)");
    }
  }
  if ((log.speed_unit == "erpm" || log.speed_unit == "erpm100") && request.poles <= 0) {
    throw UsageError("--speed-unit " + log.speed_unit +
                     ": expected --poles N (the motor's magnet count, Betaflight motor_poles, e.g. 14), found none");
  }
}

// Every row's time [s] (NaN for a row without one) and line, and each motor's command and speed as logged.
struct RawSamples {
  std::vector<double> times;
  std::vector<int> lines;
  std::vector<OptionalColumn> commands, speeds;
};

// A row without a time is skipped (and counted in log.notes); time must never go back.
RawSamples ReadSamples(const std::filesystem::path& path, const Table& t, const ColumnRoles& roles, MotorLog& log) {
  const double time_scale = TimeScale(log.time_unit);
  RawSamples raw;
  raw.commands.resize(roles.commands.size());
  raw.speeds.resize(roles.speeds.size());
  raw.times.reserve(t.rows.size());
  raw.lines.reserve(t.rows.size());
  for (OptionalColumn& column : raw.commands) column.Reserve(t.rows.size());
  for (OptionalColumn& column : raw.speeds) column.Reserve(t.rows.size());
  int no_time = 0;
  double previous = -INFINITY;
  int previous_line = 0;
  for (const Row& row : t.rows) {
    const std::optional<double> tv = Cell(t, row, roles.time);
    for (std::size_t m = 0; m < roles.commands.size(); ++m) {
      raw.commands[m].push_back(Cell(t, row, roles.commands[m]));
      raw.speeds[m].push_back(Cell(t, row, roles.speeds[m]));
    }
    if (!tv) {
      ++no_time;
      for (std::size_t m = 0; m < roles.commands.size(); ++m) raw.commands[m].ResetBack();
      raw.times.push_back(NAN);
      raw.lines.push_back(row.line);
      continue;
    }
    const double seconds = *tv * time_scale;
    if (seconds < previous) {
      throw MakeCellError(path, row.line, roles.time + 1, "column " + Quoted(t.header[roles.time], 48),
                          "time that never goes back",
                          ShortestText(*tv) + " after " + ShortestText(previous / time_scale) + " (line " +
                              std::to_string(previous_line) + ")");
    }
    previous = seconds;
    previous_line = row.line;
    raw.times.push_back(seconds);
    raw.lines.push_back(row.line);
  }
  if (no_time > 0) log.notes.push_back(std::to_string(no_time) + " rows without a time skipped");
  return raw;
}

// The command unit: given, else "us" in a header, else recognised from the values (and said so).
void ChooseCommandUnit(const std::filesystem::path& path, const Table& t, const ColumnRoles& roles,
                       const RawSamples& raw, const MotorLogRequest& request, MotorLog& log) {
  log.command_unit = request.command_unit;
  if (!log.command_unit.empty()) return;
  for (const int c : roles.commands) {
    if (HeaderUnit(t.header[c]) == "us") log.command_unit = "pwm_us";
  }
  if (!log.command_unit.empty()) return;
  double lo = INFINITY, hi = -INFINITY;
  for (const OptionalColumn& column : raw.commands) {
    for (std::size_t i = 0; i < column.size(); ++i) {
      if (const std::optional<double> v = column[i]) lo = std::min(lo, *v), hi = std::max(hi, *v);
    }
  }
  if (!std::isfinite(lo)) {
    throw MakeInputError(path, t.header_line, "--command " + Quoted(t.header[roles.commands[0]]), "command values",
                         "an empty column");
  }
  if (lo >= 0.0 && hi <= 1.0) {
    log.command_unit = "normalized";
  } else if (lo >= 800.0 && hi <= 2200.0) {
    log.command_unit = "pwm_us";
  } else if (lo >= 0.0 && hi <= 2047.0) {
    log.command_unit = "dshot";
  } else {
    throw MakeInputError(path, t.header_line, "--command " + Quoted(t.header[roles.commands[0]]),
                         "values of PWM 800..2200 us, DShot 0..2047 or normalised 0..1 (or pass --command-unit)",
                         "values from " + ShortestText(lo) + " to " + ShortestText(hi));
  }
  log.notes.push_back("command unit: " + log.command_unit + ", recognised from the values " + ShortestText(lo) + ".." +
                      ShortestText(hi) + " (--command-unit to override)");
}

// Motor m's samples in SI units inside the window; a sample without command or speed is skipped (and counted),
// a value beyond what a motor can do is refused at its cell.
MotorChannel BuildChannel(const std::filesystem::path& path, const Table& t, const ColumnRoles& roles, std::size_t m,
                          const RawSamples& raw, const MotorLogRequest& request, MotorLog& log) {
  const double speed_scale = log.speed_unit == "rpm"    ? 2.0 * std::numbers::pi / 60.0
                             : log.speed_unit == "erpm" ? 2.0 * std::numbers::pi / 60.0 / (request.poles / 2)
                             : log.speed_unit == "erpm100"
                                 ? logs::BlackboxErpmFieldToRadPerSecond(1.0, request.poles)
                                 : 1.0;
  MotorChannel channel;
  channel.name = t.header[roles.speeds[m]];
  int skipped = 0, outside = 0;
  for (std::size_t i = 0; i < raw.times.size(); ++i) {
    if (std::isnan(raw.times[i])) continue;
    if ((request.start_s && raw.times[i] < *request.start_s) || (request.end_s && raw.times[i] > *request.end_s)) {
      ++outside;
      continue;
    }
    if (!raw.commands[m][i] || !raw.speeds[m][i]) {
      ++skipped;
      continue;
    }
    bool driven = true;
    const double throttle = ThrottleFromCommand(*raw.commands[m][i], log.command_unit, &driven);
    const double speed = *raw.speeds[m][i] * speed_scale;
    for (const auto& [column, option, beyond] :
         {std::tuple(roles.commands[m], "--command", ThrottleBeyondLimit(*raw.commands[m][i], log.command_unit)),
          std::tuple(roles.speeds[m], "--speed", RotorSpeedBeyondLimit(*raw.speeds[m][i], log.speed_unit, speed_scale))}) {
      if (beyond.empty()) continue;
      throw InputError(path.string() + ":" + std::to_string(raw.lines[i]) + ":" + std::to_string(column + 1) +
                       ": column " + Quoted(t.header[column], 48) + " (" + option + "): " + beyond);
    }
    channel.time_s.push_back(raw.times[i]);
    channel.throttle.push_back(throttle);
    channel.driven.push_back(driven);
    channel.speed_rad_s.push_back(speed);
  }
  if (skipped > 0) {
    log.notes.push_back(channel.name + ": " + std::to_string(skipped) + " samples with an empty command or speed cell skipped");
  }
  if (channel.time_s.size() < 2) {
    throw MakeInputError(path, t.header_line, "--speed " + Quoted(channel.name),
                         "at least two samples with time, command and speed" +
                             std::string(request.start_s || request.end_s ? " within --start/--end" : ""),
                         std::to_string(channel.time_s.size()) +
                             (outside > 0 ? " (" + std::to_string(outside) + " outside the window)" : ""));
  }
  return channel;
}
}  // namespace

MotorLog ReadMotorLog(const std::filesystem::path& path, const MotorLogRequest& original_request) {
  CheckUnit("--format", original_request.format, {"auto", "rcbenchmark", "csv", "ulog", "dataflash", "blackbox"});
  CheckMotorPoles(original_request.poles);
  logs::LogFormat flight_log = logs::LogFormat::kUnknown;
  if (original_request.format != "csv" && original_request.format != "rcbenchmark" && std::filesystem::is_regular_file(path)) {
    flight_log = logs::DetectLogFileFormat(path);
  }
  const auto expected = [&](const char* format, logs::LogFormat wanted) {
    if (original_request.format == format && flight_log != wanted) {
      throw MakeInputError(path, 0, "--format " + std::string(format), "a " + std::string(format) + " log",
                           "a file of another kind (" + std::string(logs::LogFormatName(flight_log)) + ")");
    }
  };
  expected("ulog", logs::LogFormat::kUlog);
  expected("dataflash", logs::LogFormat::kDataflash);
  expected("blackbox", logs::LogFormat::kBlackboxCsv);
  if (flight_log == logs::LogFormat::kUlog || flight_log == logs::LogFormat::kDataflash) {
    return ReadFlightLogMotors(path, flight_log, original_request);
  }
  const bool blackbox = flight_log == logs::LogFormat::kBlackboxCsv;
  MotorLog log;
  const MotorLogRequest request = blackbox ? WithBlackboxColumns(path, original_request, log.notes) : original_request;
  CheckRequest(request);
  const Table t = ReadTable(path, request.max_log_bytes);
  log.path = path;
  log.rows = static_cast<int>(t.rows.size());
  const ColumnRoles roles = ChooseColumns(path, t, request, blackbox, log);
  log.time_column = t.header[roles.time];
  ChooseTimeAndSpeedUnits(t, roles, request, log);
  const RawSamples raw = ReadSamples(path, t, roles, log);
  ChooseCommandUnit(path, t, roles, raw, request, log);
  for (std::size_t m = 0; m < roles.commands.size(); ++m) {
    MotorChannel channel = BuildChannel(path, t, roles, m, raw, request, log);
    log.command_columns.push_back(t.header[roles.commands[m]]);
    log.speed_columns.push_back(channel.name);
    log.channels.push_back(std::move(channel));
  }
  return log;
}

}  // namespace quadtune
