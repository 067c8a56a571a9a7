// printf-style formatting into a std::string (the reports' tables and one-line messages), of any length;
// relative changes as reports print them.
#pragma once

#include <cmath>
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

/// The relative change from `from` to `to` for reports: "+12.3 %", or "-" where it is undefined (a value
/// that is not finite, a change from 0, a percentage that overflows).
inline std::string PercentChange(double from, double to) {
  if (std::isfinite(from) && from == to) return "+0.0 %";
  const double percent = 100.0 * (to - from) / std::fabs(from);
  return std::isfinite(percent) ? Format("%+.1f %%", percent) : "-";
}

}  // namespace quadtune
