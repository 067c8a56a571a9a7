// Strict reading of YAML config files: required keys present, no unknown or repeated keys, numbers
// that are numbers, and every error an InputError naming FILE:LINE and the dotted key.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "io/input_error.hpp"

namespace quadtune {

/// Where every key of one file was written, by dotted key ("motor.delay_s", "rotors[2].spin").
class YamlLines {
 public:
  explicit YamlLines(std::filesystem::path path) : path_(std::move(path)) {}
  void Record(const std::string& key, int line) { lines_.emplace(key, line); }
  /// 1-based line of `key`, or of its nearest recorded parent; 0 if none.
  [[nodiscard]] int LineOf(std::string_view key) const;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// Turns a core validation message "key: expected …, found …" into "FILE:LINE: key: …".
  [[nodiscard]] InputError Locate(const std::exception& validation_error) const;

 private:
  std::filesystem::path path_;
  std::map<std::string, int, std::less<>> lines_;
};

class YamlMap {
 public:
  /// Reads `path` (an existing YAML file whose top level is a map). `what` names the file kind in
  /// messages, e.g. "airframe file".
  static YamlMap LoadFile(const std::filesystem::path& path, std::string_view what);

  YamlMap(std::shared_ptr<YamlLines> lines, const YAML::Node& node, std::string prefix, int line);

  /// Whether `key` is present; it counts as a known key (for optional keys).
  [[nodiscard]] bool Has(std::string_view key) const;
  /// Whether `key` is present, without making it a known key (to recognise the wrong kind of file).
  [[nodiscard]] bool Mentions(std::string_view key) const;
  /// A required number. `unit` is shown in messages ("kg", "" for none).
  double Number(std::string_view key, std::string_view unit);
  std::optional<double> OptionalNumber(std::string_view key, std::string_view unit);
  /// A required scalar read as text; `expected` describes it in messages.
  std::string Text(std::string_view key, std::string_view expected);
  std::optional<std::string> OptionalText(std::string_view key, std::string_view expected);
  /// A required nested map.
  YamlMap& Map(std::string_view key);
  /// The maps of a required list of exactly `count` maps.
  std::vector<YamlMap*> ListOfMaps(std::string_view key, std::size_t count, std::string_view what);
  /// A required list of exactly `count` numbers.
  std::vector<double> ListOfNumbers(std::string_view key, std::size_t count, std::string_view unit);
  /// A map of text values (e.g. sources:), in file order.
  std::vector<std::pair<std::string, std::string>> TextMap(std::string_view key);

  /// Throws for the first key of this map or of any map read through it that was never asked for.
  void RejectUnknown() const;
  /// Throws "FILE:LINE: prefix+key: expected …, found …" at the line of `key` (this map's line if absent).
  [[noreturn]] void Fail(std::string_view key, std::string_view expected, std::string_view found) const;

  [[nodiscard]] std::string FullKey(std::string_view key) const { return prefix_ + std::string(key); }
  [[nodiscard]] const YamlLines& lines() const { return *lines_; }
  [[nodiscard]] int line() const { return line_; }

 private:
  struct Entry {
    std::string key;
    int line = 0;
    YAML::Node value;
    bool used = false;
  };
  Entry* Find(std::string_view key);
  Entry& Require(std::string_view key, std::string_view expected);
  double NumberOf(const YAML::Node& value, const std::string& full_key, int line, std::string_view unit) const;

  std::shared_ptr<YamlLines> lines_;
  std::string prefix_;
  int line_ = 0;
  std::vector<Entry> entries_;
  mutable std::vector<std::string> asked_;  // every key the reader asked for, present or not
  std::map<std::string, std::unique_ptr<YamlMap>, std::less<>> children_;
};

/// 1-based line of `node` in its file; 0 if yaml-cpp has no mark for it.
int LineOfNode(const YAML::Node& node);

/// Edit (Levenshtein) distance, to point at a misspelt key when a required one is missing.
std::size_t Distance(std::string_view a, std::string_view b);

/// A short description of a node's kind for "found …": "a map", "a list", "'text'", "nothing".
std::string DescribeNode(const YAML::Node& node);

/// Whether `name` can name a file or a folder as it is: ASCII letters, digits, '.', '_' and '-' only
/// (whatever the locale), not empty, not "." or "..". The rule of the problem and airframe `name`s.
bool IsPlainName(std::string_view name);
/// The expected part of the message refusing a name that is not plain; `use` says what it names.
std::string PlainNameExpected(std::string_view use);

}  // namespace quadtune
