// Bad user input (a config, a CSV, a command line): one exception type whose message is ONE line,
//   FILE:LINE: KEY: expected …, found …
// so that the front end can print it as is and exit non-zero (docs/architecture.md "Command-line contract").
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace quadtune {

/// An error in a file the user gave us. what() is a single line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& one_line);
};

/// An error in the command line itself (exit code 2 rather than 1).
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& one_line);
};

/// "FILE:LINE: KEY: expected EXPECTED, found FOUND". `line` is 1-based; 0 leaves it out, an empty
/// key leaves it out.
InputError MakeInputError(const std::filesystem::path& file, int line, std::string_view key,
                          std::string_view expected, std::string_view found);
/// The same at a cell of a CSV file: "FILE:LINE:COLUMN: KEY: expected EXPECTED, found FOUND" (1-based
/// `column`, the cell's first character or its number as the reader counts them).
InputError MakeCellError(const std::filesystem::path& file, int line, int column, std::string_view key,
                         std::string_view expected, std::string_view found);

/// `text` with line breaks and tabs turned into spaces (messages must stay on one line).
std::string OneLine(std::string_view text);

/// 'text' in single quotes, shortened to `max_chars` with "…" (for "found" parts quoting user data).
std::string Quoted(std::string_view text, std::size_t max_chars = 40);

}  // namespace quadtune
