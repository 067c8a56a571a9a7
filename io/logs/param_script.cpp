// Reading PX4 parameter scripts and QGC .params files (formats in param_script.hpp). The files are small
// (an airframe is a few KiB, a full .params ~40 KiB); they are read whole, up to a cap, and split into
// shell-like words.
#include "io/logs/param_script.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>
#include <optional>
#include <set>

namespace quadtune::logs {
namespace {

constexpr std::size_t kMaxFileBytes = std::size_t{16} << 20;
constexpr std::size_t kReadChunkBytes = std::size_t{64} << 10;
constexpr std::size_t kMaxOverrideNotes = 20;

[[noreturn]] void Fail(std::string_view file_name, std::int64_t line, std::string_view expected,
                       std::string_view found) {
  std::string message(file_name);
  message += ':' + std::to_string(line) + ": expected ";
  message.append(expected);
  message += ", found ";
  message.append(found);
  throw LogFormatError(message);
}

std::string Quoted(std::string_view text) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "\"";
  out.append(text.substr(0, kMaxShown));
  if (text.size() > kMaxShown) out += "...";
  out += '"';
  return out;
}

/// The whole stream, refusing more than kMaxFileBytes.
std::string ReadAll(std::istream& in, std::string_view file_name) {
  std::string text;
  std::vector<char> chunk(kReadChunkBytes);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (text.size() + got > kMaxFileBytes) {
      const auto line = 1 + std::count(text.begin(), text.end(), '\n');
      Fail(file_name, line, "a parameter file of at most " + std::to_string(kMaxFileBytes) + " bytes",
           "a larger one");
    }
    text.append(chunk.data(), got);
  }
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  return text;
}

/// Lines without their LF/CRLF.
std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const std::size_t newline = text.find('\n');
    std::string_view line = text.substr(0, newline);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (newline == std::string_view::npos) break;
    text.remove_prefix(newline + 1);
  }
  return lines;
}

/// Shell-like words: split at blanks, "..." and '...' quoting (quotes removed), a word starting with
/// `#` ends the line.
std::vector<std::string> Words(std::string_view line) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i >= line.size() || line[i] == '#') break;
    std::string word;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') {
      const char c = line[i++];
      if (c == '"' || c == '\'') {
        const std::size_t close = line.find(c, i);
        const std::size_t stop = close == std::string_view::npos ? line.size() : close;
        word.append(line.substr(i, stop - i));
        i = stop == line.size() ? stop : stop + 1;
      } else {
        word += c;
      }
    }
    words.push_back(std::move(word));
  }
  return words;
}

bool IsParameterName(std::string_view name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
         });
}

std::optional<double> NumberFrom(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<long> IntegerFrom(std::string_view text) {
  long value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

/// A script value is an integer when written as one (PX4 parses the text by the parameter's type; the
/// script itself only shows how it is written).
bool WrittenAsInteger(std::string_view text) {
  return text.find_first_of(".eE") == std::string_view::npos;
}

/// One parameter being built, with where it was last set.
struct Entry {
  Parameter parameter;
  std::int64_t line = 0;       ///< of the line that gave the value
  bool set_by_value = false;  ///< a `param set` (or .params) line gave the value
};

class ParameterTable {
 public:
  explicit ParameterTable(std::string_view file_name) : file_name_(file_name) {}

  /// `param set` or a .params line: the value.
  void SetValue(const std::string& name, double value, bool is_integer, std::int64_t line) {
    Entry& entry = Slot(name, value, line);
    entry.parameter.value = value;
    entry.parameter.is_integer = is_integer;
    entry.set_by_value = true;
    entry.line = line;
  }

  /// `param set-default`: the default, and the value unless a `param set` gave one.
  void SetDefault(const std::string& name, double value, bool is_integer, std::int64_t line) {
    Entry& entry = Slot(name, value, line, " (default only: the value of the param set stays)");
    entry.parameter.default_value = value;
    if (!entry.set_by_value) {
      entry.parameter.value = value;
      entry.parameter.is_integer = is_integer;
      entry.line = line;
    }
  }

  std::vector<Parameter> Sorted() const {
    std::vector<Parameter> parameters;
    for (const auto& [name, entry] : entries_) parameters.push_back(entry.parameter);
    return parameters;
  }

  const std::vector<std::string>& overrides() const { return overrides_; }
  std::size_t override_count() const { return override_count_; }

 private:
  /// The entry of `name`, noting when an earlier line set it (`if_value_kept` is added to that note
  /// when the earlier line was a `param set` and this one only sets the default).
  Entry& Slot(const std::string& name, double new_value, std::int64_t line, std::string_view if_value_kept = "") {
    auto [it, inserted] = entries_.try_emplace(name);
    Entry& entry = it->second;
    if (inserted) {
      entry.parameter.name = name;
    } else if (++override_count_ <= kMaxOverrideNotes) {
      overrides_.push_back(std::string(file_name_) + ":" + std::to_string(line) + ": " + name +
                           " set again (was " + NumberText(entry.parameter.value) + " from line " +
                           std::to_string(entry.line) + ", now " + NumberText(new_value) + ")" +
                           std::string(entry.set_by_value ? if_value_kept : ""));
    }
    return entry;
  }

  static std::string NumberText(double value) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
  }

  std::string_view file_name_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> overrides_;
  std::size_t override_count_ = 0;
};

/// What the reader saw, for the notes.
struct LineCounts {
  std::int64_t script_parameters = 0, qgc_parameters = 0, comments = 0, blank = 0, shell = 0;
  std::int64_t conditional_parameters = 0, first_conditional_line = 0;
  std::set<long> qgc_components;
};

/// `param set NAME VALUE [fail]` / `param set-default [-s] NAME VALUE [fail]`, words[0..1] already checked.
void ReadParamCommand(const std::vector<std::string>& words, std::int64_t line, std::string_view file_name,
                      ParameterTable& table) {
  const bool is_default = words[1] == "set-default";
  std::size_t next = 2;
  while (next < words.size() && words[next] == "-s") ++next;
  const std::string command = "param " + words[1];
  if (next >= words.size()) Fail(file_name, line, "a parameter name after " + command, "the end of the line");
  const std::string& name = words[next];
  if (!IsParameterName(name)) Fail(file_name, line, "a parameter name after " + command, Quoted(name));
  if (next + 1 >= words.size()) {
    Fail(file_name, line, "a value after " + command + " " + name, "the end of the line");
  }
  const std::string& value_text = words[next + 1];
  const std::optional<double> value = NumberFrom(value_text);
  if (!value) Fail(file_name, line, "a number as the value of " + name, Quoted(value_text));
  if (next + 2 < words.size() && !(words[next + 2] == "fail" && next + 3 == words.size())) {
    Fail(file_name, line, "the end of the line or `fail` after " + command + " " + name + " " + value_text,
         Quoted(words[next + 2]));
  }
  if (is_default) {
    table.SetDefault(name, *value, WrittenAsInteger(value_text), line);
  } else {
    table.SetValue(name, *value, WrittenAsInteger(value_text), line);
  }
}

/// A QGC .params data line has five words, the first two and the last integers.
bool LooksLikeQgcLine(const std::vector<std::string>& words) {
  return words.size() == 5 && IntegerFrom(words[0]) && IntegerFrom(words[1]) && IntegerFrom(words[4]) &&
         IsParameterName(words[2]);
}

/// `Vehicle-Id Component-Id Name Value Type` (QGC's "Save to file"); Type is MAV_PARAM_TYPE.
void ReadQgcLine(const std::vector<std::string>& words, std::int64_t line, std::string_view file_name,
                 ParameterTable& table, LineCounts& counts) {
  const long type = *IntegerFrom(words[4]);
  if (type < 1 || type > 10) Fail(file_name, line, "a MAV_PARAM_TYPE 1..10 for " + words[2], Quoted(words[4]));
  const std::optional<double> value = NumberFrom(words[3]);
  if (!value) Fail(file_name, line, "a number as the value of " + words[2], Quoted(words[3]));
  counts.qgc_components.insert(*IntegerFrom(words[1]));
  table.SetValue(words[2], *value, type <= 8, line);
}

std::vector<std::string> Notes(const LineCounts& counts, const ParameterTable& table, std::string_view file_name) {
  std::vector<std::string> notes;
  const std::string file(file_name);
  const std::int64_t skipped = counts.comments + counts.blank + counts.shell;
  std::string read = file + ": read " + std::to_string(counts.script_parameters) + " param set line(s)";
  if (counts.qgc_parameters > 0) read += " and " + std::to_string(counts.qgc_parameters) + " .params line(s)";
  notes.push_back(read + "; skipped " + std::to_string(skipped) + " other line(s) (" +
                  std::to_string(counts.comments) + " comment, " + std::to_string(counts.blank) + " blank, " +
                  std::to_string(counts.shell) + " shell)");
  if (counts.conditional_parameters > 0) {
    notes.push_back(file + ":" + std::to_string(counts.first_conditional_line) + ": " +
                    std::to_string(counts.conditional_parameters) +
                    " param line(s) inside if ... fi applied as if their condition held");
  }
  if (counts.qgc_components.size() > 1) {
    notes.push_back(file + ": .params lines of " + std::to_string(counts.qgc_components.size()) +
                    " components; a later line for the same name wins");
  }
  for (const std::string& line : table.overrides()) notes.push_back(line);
  if (table.override_count() > table.overrides().size()) {
    notes.push_back(file + ": " + std::to_string(table.override_count() - table.overrides().size()) +
                    " more values set again");
  }
  return notes;
}

}  // namespace

std::vector<Parameter> ReadPx4ParamScript(std::istream& in, std::string_view file_name,
                                          std::vector<std::string>* notes) {
  const std::string text = ReadAll(in, file_name);
  ParameterTable table(file_name);
  LineCounts counts;
  int if_depth = 0;
  std::int64_t line_number = 0;
  for (std::string_view line : SplitLines(text)) {
    ++line_number;
    const std::vector<std::string> words = Words(line);
    if (words.empty()) {
      const std::size_t first = line.find_first_not_of(" \t");
      ++(first == std::string_view::npos ? counts.blank : counts.comments);
      continue;
    }
    if (words[0] == "param" && words.size() >= 2 && (words[1] == "set" || words[1] == "set-default")) {
      ReadParamCommand(words, line_number, file_name, table);
      ++counts.script_parameters;
      if (if_depth > 0 && counts.conditional_parameters++ == 0) counts.first_conditional_line = line_number;
      continue;
    }
    if (LooksLikeQgcLine(words)) {
      ReadQgcLine(words, line_number, file_name, table, counts);
      ++counts.qgc_parameters;
      continue;
    }
    // Any other shell line; if/fi only tracked to say which param lines were conditional.
    if (words[0] == "if") ++if_depth;
    if (words[0] == "fi" && if_depth > 0) --if_depth;
    ++counts.shell;
  }
  if (notes != nullptr) {
    for (std::string& note : Notes(counts, table, file_name)) notes->push_back(std::move(note));
  }
  return table.Sorted();
}

bool LooksLikePx4ParamScript(std::string_view text_start) {
  if (text_start.find('\0') != std::string_view::npos) return false;  // binary (a ULog, a DataFlash log)
  for (std::string_view line : SplitLines(text_start)) {
    if (line.rfind("# Onboard parameters for", 0) == 0 || line.rfind("# Vehicle-Id Component-Id Name", 0) == 0 ||
        line.rfind("# @name ", 0) == 0 || line.rfind(". ${R}etc/init.d/", 0) == 0) {
      return true;
    }
    const std::vector<std::string> words = Words(line);
    if (words.size() >= 3 && words[0] == "param" && (words[1] == "set" || words[1] == "set-default")) return true;
    if (LooksLikeQgcLine(words)) return true;
  }
  return false;
}

}  // namespace quadtune::logs
