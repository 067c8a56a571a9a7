// A minimal JSON writer for --json output: one compact object, keys in the order written,
// non-finite numbers as null, strings as valid UTF-8 whatever bytes they were given (each maximal
// ill-formed subsequence → U+FFFD, as Unicode recommends) with control characters escaped.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace quadtune {

/// The version of the layout of quadtune's JSON documents: raised when a key is renamed or removed, or
/// changes meaning (adding keys keeps it).
inline constexpr int kJsonSchemaVersion = 1;

class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& out) : out_(out) {}

  JsonWriter& BeginObject();
  /// The top-level object of a document quadtune writes: {"command": …, "schema_version": …,
  /// "quadtune_version": …, then the caller's keys.
  JsonWriter& BeginDocument(std::string_view command);
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(std::string_view key);
  JsonWriter& Number(double value);  ///< shortest round-trip text; NaN and ±inf → null
  JsonWriter& Integer(std::int64_t value);
  /// A number already formatted as JSON number text (e.g. a float32 at its own precision).
  JsonWriter& NumberText(std::string_view text);
  JsonWriter& Bool(bool value);
  JsonWriter& String(std::string_view value);
  JsonWriter& Null();

  /// Key(key) followed by the value.
  JsonWriter& Field(std::string_view key, double value) { return Key(key).Number(value); }
  JsonWriter& Field(std::string_view key, std::string_view value) { return Key(key).String(value); }
  JsonWriter& IntegerField(std::string_view key, std::int64_t value) { return Key(key).Integer(value); }
  JsonWriter& BoolField(std::string_view key, bool value) { return Key(key).Bool(value); }

 private:
  void BeforeValue();

  std::ostream& out_;
  std::vector<bool> first_;  // per open container: nothing written in it yet
  bool after_key_ = false;
};

/// `text` as a JSON string literal, quotes included: valid UTF-8, bytes that are not → U+FFFD.
std::string JsonQuoted(std::string_view text);

}  // namespace quadtune
