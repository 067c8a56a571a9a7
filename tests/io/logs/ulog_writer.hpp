// A tiny ULog writer for synthetic files in the tests (the ULog reader's own tests, and readers that build
// on it such as io/log_vehicle): messages as PX4's "ULog File Format" (PX4-Autopilot
// docs/en/dev_log/ulog_file_format.md) defines them, little-endian.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace quadtune::logs::synthetic {

/// Little-endian bytes of a message payload or a D record.
class Bytes {
 public:
  template <typename T>
  Bytes& Put(T value) {
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
    text_.append(raw, sizeof(T));
    return *this;
  }
  Bytes& U8(std::uint8_t v) { return Put(v); }
  Bytes& U16(std::uint16_t v) { return Put(v); }
  Bytes& I32(std::int32_t v) { return Put(v); }
  Bytes& U64(std::uint64_t v) { return Put(v); }
  Bytes& F32(float v) { return Put(v); }
  Bytes& Text(std::string_view s) {
    text_ += s;
    return *this;
  }
  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

class UlogWriter {
 public:
  explicit UlogWriter(std::uint8_t version = 1, std::uint64_t start_us = 1'000'000) {
    file_ = std::string("ULog\x01\x12\x35", 7);
    file_ += static_cast<char>(version);
    file_ += Bytes().U64(start_us).str();
  }

  UlogWriter& Message(char type, std::string_view payload) {
    file_ += Bytes().U16(static_cast<std::uint16_t>(payload.size())).str();
    file_ += type;
    file_ += payload;
    return *this;
  }
  UlogWriter& FlagBits(std::array<std::uint8_t, 8> compat, std::array<std::uint8_t, 8> incompat,
                       std::array<std::uint64_t, 3> appended_offsets = {}) {
    Bytes b;
    for (auto c : compat) b.U8(c);
    for (auto c : incompat) b.U8(c);
    for (auto o : appended_offsets) b.U64(o);
    return Message('B', b.str());
  }
  UlogWriter& Format(std::string_view text) { return Message('F', text); }
  UlogWriter& Info(std::string_view key, std::string_view value) {
    return Message('I', Bytes().U8(static_cast<std::uint8_t>(key.size())).Text(key).Text(value).str());
  }
  UlogWriter& MultiInfo(bool continued, std::string_view key, std::string_view value) {
    return Message('M', Bytes().U8(continued).U8(static_cast<std::uint8_t>(key.size())).Text(key).Text(value).str());
  }
  UlogWriter& ParamFloat(std::string_view name, float value) { return Param('P', "float ", name, Bytes().F32(value)); }
  UlogWriter& ParamInt(std::string_view name, std::int32_t value) {
    return Param('P', "int32_t ", name, Bytes().I32(value));
  }
  UlogWriter& DefaultFloat(std::uint8_t types, std::string_view name, float value) {
    const std::string key = "float " + std::string(name);
    return Message('Q', Bytes().U8(types).U8(static_cast<std::uint8_t>(key.size())).Text(key).F32(value).str());
  }
  UlogWriter& Subscribe(std::uint8_t multi_id, std::uint16_t msg_id, std::string_view name) {
    return Message('A', Bytes().U8(multi_id).U16(msg_id).Text(name).str());
  }
  UlogWriter& Unsubscribe(std::uint16_t msg_id) { return Message('R', Bytes().U16(msg_id).str()); }
  UlogWriter& Data(std::uint16_t msg_id, const Bytes& record) {
    return Message('D', Bytes().U16(msg_id).Text(record.str()).str());
  }
  UlogWriter& Logged(char level, std::uint64_t t_us, std::string_view text) {
    return Message('L', Bytes().U8(static_cast<std::uint8_t>(level)).U64(t_us).Text(text).str());
  }
  UlogWriter& Tagged(char level, std::uint16_t tag, std::uint64_t t_us, std::string_view text) {
    return Message('C', Bytes().U8(static_cast<std::uint8_t>(level)).U16(tag).U64(t_us).Text(text).str());
  }
  UlogWriter& Dropout(std::uint16_t ms) { return Message('O', Bytes().U16(ms).str()); }
  UlogWriter& Sync() { return Message('S', std::string("\x2f\x73\x13\x20\x25\x0c\xbb\x12", 8)); }
  UlogWriter& Raw(std::string_view bytes) {
    file_ += bytes;
    return *this;
  }

  std::size_t size() const { return file_.size(); }
  const std::string& str() const { return file_; }

 private:
  UlogWriter& Param(char type, std::string_view type_prefix, std::string_view name, const Bytes& value) {
    const std::string key = std::string(type_prefix) + std::string(name);
    return Message(type, Bytes().U8(static_cast<std::uint8_t>(key.size())).Text(key).Text(value.str()).str());
  }

  std::string file_;
};

constexpr std::array<std::uint8_t, 8> kNoFlags{};

}  // namespace quadtune::logs::synthetic
