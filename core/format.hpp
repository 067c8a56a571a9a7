// printf-style formatting into a std::string (the reports' tables and one-line messages), of any length.
#pragma once

#include <cstdio>
#include <string>

namespace quadtune {

template <typename... Values>
std::string Format(const char* format, Values... values) {
  char text[256];
  const int length = std::snprintf(text, sizeof text, format, values...);
  if (length < 0) return {};
  if (static_cast<std::size_t>(length) < sizeof text) return std::string(text, static_cast<std::size_t>(length));
  std::string long_text(static_cast<std::size_t>(length) + 1, '\0');
  std::snprintf(long_text.data(), long_text.size(), format, values...);
  long_text.resize(static_cast<std::size_t>(length));
  return long_text;
}

}  // namespace quadtune
