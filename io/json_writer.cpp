#include "io/json_writer.hpp"

#include <cmath>
#include <cstdio>

#include "io/manifest.hpp"
#include "io/number_text.hpp"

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

std::string JsonQuoted(std::string_view text) {
  std::string quoted = "\"";
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (static_cast<unsigned char>(c) >= 0x80) {
      std::size_t bad = 0;
      if (const std::size_t length = Utf8Length(text, i, bad); length > 0) {
        quoted += text.substr(i, length);
        i += length - 1;
      } else {
        quoted += "\xEF\xBF\xBD";  // U+FFFD: JSON is UTF-8, and the bytes are not
        i += bad - 1;
      }
      continue;
    }
    switch (c) {
      case '"': quoted += "\\\""; break;
      case '\\': quoted += "\\\\"; break;
      case '\n': quoted += "\\n"; break;
      case '\r': quoted += "\\r"; break;
      case '\t': quoted += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escape[8];
          std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
          quoted += escape;
        } else {
          quoted += c;
        }
    }
  }
  return quoted + "\"";
}

void JsonWriter::BeforeValue() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.empty()) {
    if (!first_.back()) out_ << ',';
    first_.back() = false;
  }
}

JsonWriter& JsonWriter::BeginObject() {
  BeforeValue();
  out_ << '{';
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::BeginDocument(std::string_view command) {
  return BeginObject()
      .Field("command", command)
      .IntegerField("schema_version", kJsonSchemaVersion)
      .Field("quadtune_version", QuadtuneVersion());
}

JsonWriter& JsonWriter::EndObject() {
  out_ << '}';
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  BeforeValue();
  out_ << '[';
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  out_ << ']';
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::Key(std::string_view key) {
  BeforeValue();
  out_ << JsonQuoted(key) << ':';
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::Number(double value) {
  BeforeValue();
  if (std::isfinite(value)) {
    out_ << ShortestText(value);
  } else {
    out_ << "null";
  }
  return *this;
}

JsonWriter& JsonWriter::NumberText(std::string_view text) {
  BeforeValue();
  out_ << text;
  return *this;
}

JsonWriter& JsonWriter::Integer(std::int64_t value) {
  BeforeValue();
  out_ << value;
  return *this;
}

JsonWriter& JsonWriter::Bool(bool value) {
  BeforeValue();
  out_ << (value ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::String(std::string_view value) {
  BeforeValue();
  out_ << JsonQuoted(value);
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue();
  out_ << "null";
  return *this;
}

}  // namespace quadtune
