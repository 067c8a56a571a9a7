#include "io/utf8.hpp"

#include <cstddef>

namespace quadtune {
namespace {

// The length of the well-formed UTF-8 sequence that starts at text[at] (Unicode, Table 3-7: no
// overlong forms, no surrogates, nothing above U+10FFFF), or 0 with `bad` = the length of its maximal
// valid start (at least 1), which becomes one U+FFFD.
std::size_t Utf8Length(std::string_view text, std::size_t at, std::size_t& bad) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[at + k]); };
  const unsigned char lead = byte(0);
  std::size_t length = 0;
  unsigned char low = 0x80, high = 0xBF;  // the range of the second byte
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) low = 0xA0;   // overlong below U+0800
    if (lead == 0xED) high = 0x9F;  // the surrogates U+D800..U+DFFF
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) low = 0x90;   // overlong below U+10000
    if (lead == 0xF4) high = 0x8F;  // above U+10FFFF
  }
  bad = 1;  // a continuation byte, C0 and C1 (overlong), F5..FF: never a first byte
  for (std::size_t k = 1; k < length; ++k, bad = k) {
    if (at + k >= text.size()) return 0;
    const unsigned char next = byte(k);
    if (next < (k == 1 ? low : 0x80) || next > (k == 1 ? high : 0xBF)) return 0;
  }
  return length;
}

}  // namespace

std::string ValidUtf8(std::string_view text) {
  std::string valid;
  valid.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (static_cast<unsigned char>(text[i]) < 0x80) {
      valid += text[i];
      continue;
    }
    std::size_t bad = 0;
    if (const std::size_t length = Utf8Length(text, i, bad); length > 0) {
      valid += text.substr(i, length);
      i += length - 1;
    } else {
      valid += "\xEF\xBF\xBD";  // U+FFFD
      i += bad - 1;
    }
  }
  return valid;
}

}  // namespace quadtune
