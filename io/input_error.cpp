#include "io/input_error.hpp"

namespace quadtune {

InputError::InputError(const std::string& one_line) : std::runtime_error(OneLine(one_line)) {}

UsageError::UsageError(const std::string& one_line) : std::runtime_error(OneLine(one_line)) {}

std::string OneLine(std::string_view text) {
  std::string line(text);
  for (char& c : line) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

std::string Quoted(std::string_view text, std::size_t max_chars) {
  std::string shown(text.substr(0, max_chars));
  if (text.size() > max_chars) shown += "…";
  std::string quoted(1, '\'');
  quoted += OneLine(shown);
  quoted += '\'';
  return quoted;
}

InputError MakeInputError(const std::filesystem::path& file, int line, std::string_view key,
                          std::string_view expected, std::string_view found) {
  return MakeCellError(file, line, 0, key, expected, found);
}

InputError MakeCellError(const std::filesystem::path& file, int line, int column, std::string_view key,
                         std::string_view expected, std::string_view found) {
  std::string msg = file.string();
  if (line > 0) {
    msg += ':';
    msg += std::to_string(line);
    if (column > 0) {
      msg += ':';
      msg += std::to_string(column);
    }
  }
  msg += ": ";
  if (!key.empty()) {
    msg += key;
    msg += ": ";
  }
  msg += "expected ";
  msg += expected;
  msg += ", found ";
  msg += found;
  return InputError(msg);
}

}  // namespace quadtune
