// Lines of a text file the user gave, with a cap on a line's length: std::getline on /dev/zero (or any
// file without line breaks) takes memory without end before std::bad_alloc.
#pragma once

#include <cstddef>
#include <filesystem>
#include <istream>
#include <string>

namespace quadtune {

/// Longer than any line of a config, parameter file or CSV quadtune reads (1 MiB).
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

/// std::getline(in, line) (false, with failbit, when there is no line left) that throws InputError
/// "FILE:LINE: expected a line of at most 1 MiB, found a longer one (…)" instead of reading on past
/// `max_bytes`. `line_number` is the 1-based number of the line being read; line 1 loses a UTF-8
/// byte-order mark it starts with.
bool GetLine(std::istream& in, std::string& line, const std::filesystem::path& file, int line_number,
             std::size_t max_bytes = kMaxLineBytes);

}  // namespace quadtune
