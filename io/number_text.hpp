// Numbers as text at the file boundary: shortest round-trip output, strict input.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace quadtune {

/// The shortest text that reads back as exactly `value` ("nan", "inf", "-inf" for non-finite values).
std::string ShortestText(double value);

/// `value` printed like printf("%.17g") (every double reads back bit-exactly).
std::string Text17(double value);

/// Parses a whole decimal number (optional sign, digits, point, exponent; nothing else, no spaces).
/// Returns nullopt for anything else, including "nan", "inf" and hexadecimal.
std::optional<double> ParseNumber(std::string_view text);

/// `value` as an int when it is a whole number an int can hold; nullopt otherwise (NaN, ±inf, 2.5,
/// 1e95: converting those with static_cast<int> is undefined behaviour).
std::optional<int> WholeInt(double value);

}  // namespace quadtune
