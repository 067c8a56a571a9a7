#include "io/yaml_reader.hpp"

#include <algorithm>
#include <fstream>

#include "io/number_text.hpp"

namespace quadtune {
namespace {

std::string WithUnit(std::string_view what, std::string_view unit) {
  std::string text(what);
  if (!unit.empty()) text += " [" + std::string(unit) + "]";
  return text;
}

}  // namespace

int LineOfNode(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

bool IsPlainName(std::string_view name) {
  if (name.empty() || name == "." || name == "..") return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  });
}

std::string PlainNameExpected(std::string_view use) {
  return "a name of letters, digits, '.', '_' or '-' in ASCII (" + std::string(use) + ")";
}

std::size_t Distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string DescribeNode(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  if (node.Tag() == "!") return "the quoted text " + Quoted(node.Scalar());
  return Quoted(node.Scalar());
}

int YamlLines::LineOf(std::string_view key) const {
  std::string k(key);
  while (!k.empty()) {
    if (const auto it = lines_.find(k); it != lines_.end()) return it->second;
    const std::size_t cut = k.find_last_of(".[");
    if (cut == std::string::npos) break;
    k.resize(cut);
  }
  return 0;
}

InputError YamlLines::Locate(const std::exception& validation_error) const {
  const std::string message = validation_error.what();
  const std::size_t colon = message.find(": ");
  const std::string key = colon == std::string::npos ? std::string() : message.substr(0, colon);
  int line = key.empty() ? 0 : LineOf(key);
  std::string located = path_.string();
  if (line > 0) located += ":" + std::to_string(line);
  return InputError(located + ": " + message);
}

namespace {

// quadtune's files nest flow collections ([...], {...}) two or three deep. yaml-cpp reports a document
// nested a thousand deep as "bad file" at its end: say what is wrong, and where it starts.
void RequireShallowFlowNesting(const std::filesystem::path& path, std::string_view text) {
  constexpr int kMaxDepth = 64;
  int depth = 0, line = 1;
  char quote = 0;
  bool comment = false;
  for (const char c : text) {
    if (c == '\n') {  // quotes are closed on their line in quadtune's files: a stray apostrophe ends here
      ++line;
      comment = false;
      quote = 0;
      continue;
    }
    if (comment) continue;
    if (quote != 0) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth) {
        throw MakeInputError(path, line, "", "YAML nested at most " + std::to_string(kMaxDepth) + " deep",
                             "deeper nesting of [ and {");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// A second document (after a "---" line that follows content) would be ignored by YAML::Load.
void RequireOneDocument(const std::filesystem::path& path, std::string_view text) {
  bool content = false;
  int line = 0;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string_view l = text.substr(at, end - at);
    ++line;
    at = end + 1;
    if (l.starts_with("---") && (l.size() == 3 || l[3] == ' ' || l[3] == '\r')) {
      if (content) throw MakeInputError(path, line, "", "one YAML document", "a second one starting here");
      continue;
    }
    const std::size_t first = l.find_first_not_of(" \t\r");
    if (first != std::string_view::npos && l[first] != '#') content = true;
  }
}

}  // namespace

YamlMap YamlMap::LoadFile(const std::filesystem::path& path, std::string_view what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) {
    throw MakeInputError(path, 0, "", "an existing " + std::string(what), "no such file");
  }
  if (std::filesystem::is_directory(status)) {
    throw MakeInputError(path, 0, "", "a YAML " + std::string(what), "a directory");
  }
  // A FIFO or a socket would block the read until someone writes to it (a config is a file on disk).
  if (std::filesystem::is_fifo(status) || std::filesystem::is_socket(status)) {
    throw MakeInputError(path, 0, "", "a YAML " + std::string(what),
                         std::filesystem::is_fifo(status) ? "a FIFO" : "a socket");
  }
  std::ifstream in(path);
  if (!in) throw MakeInputError(path, 0, "", "a readable " + std::string(what), "a file that cannot be opened");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  RequireShallowFlowNesting(path, text);
  RequireOneDocument(path, text);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::string located = path.string();
    if (e.mark.line >= 0) located += ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
    throw InputError(located + ": expected valid YAML, found a syntax error (" + e.msg + ")");
  }
  if (!root.IsDefined() || root.IsNull()) {
    throw MakeInputError(path, 1, "", "a map of " + std::string(what) + " keys", "an empty document");
  }
  if (!root.IsMap()) {
    throw MakeInputError(path, LineOfNode(root), "", "a map of " + std::string(what) + " keys",
                         DescribeNode(root));
  }
  return YamlMap(std::make_shared<YamlLines>(path), root, "", LineOfNode(root));
}

YamlMap::YamlMap(std::shared_ptr<YamlLines> lines, const YAML::Node& node, std::string prefix, int line)
    : lines_(std::move(lines)), prefix_(std::move(prefix)), line_(line) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    const auto pair = *it;  // a copy: it->first would point into a temporary proxy
    const YAML::Node key = pair.first;
    const int key_line = LineOfNode(key);
    if (!key.IsScalar()) {
      throw MakeInputError(lines_->path(), key_line, prefix_, "keys that are plain names", DescribeNode(key));
    }
    const std::string name = key.Scalar();
    for (const Entry& e : entries_) {
      if (e.key == name) {
        throw MakeInputError(lines_->path(), key_line, FullKey(name), "each key once",
                             "it again (first at line " + std::to_string(e.line) + ")");
      }
    }
    entries_.push_back({name, key_line, pair.second, false});
    lines_->Record(FullKey(name), key_line);
  }
}

YamlMap::Entry* YamlMap::Find(std::string_view key) {
  asked_.emplace_back(key);
  for (Entry& e : entries_) {
    if (e.key == key) {
      e.used = true;
      return &e;
    }
  }
  return nullptr;
}

YamlMap::Entry& YamlMap::Require(std::string_view key, std::string_view expected) {
  Entry* e = Find(key);
  if (e == nullptr) {
    std::string found = "no such key";
    for (const Entry& other : entries_) {
      if (!other.used && Distance(other.key, key) <= 2) {
        found += " (is '" + other.key + "' at line " + std::to_string(other.line) + " a misspelling?)";
        break;
      }
    }
    Fail(key, expected, found);
  }
  return *e;
}

bool YamlMap::Has(std::string_view key) const {
  asked_.emplace_back(key);
  return Mentions(key);
}

bool YamlMap::Mentions(std::string_view key) const {
  for (const Entry& e : entries_) {
    if (e.key == key) return true;
  }
  return false;
}

void YamlMap::Fail(std::string_view key, std::string_view expected, std::string_view found) const {
  int line = line_;
  for (const Entry& e : entries_) {
    if (e.key == key) line = e.line;
  }
  throw MakeInputError(lines_->path(), line, FullKey(key), expected, found);
}

double YamlMap::NumberOf(const YAML::Node& value, const std::string& full_key, int line,
                         std::string_view unit) const {
  std::optional<double> number;
  if (value.IsScalar() && value.Tag() != "!") number = ParseNumber(value.Scalar());
  if (!number) throw MakeInputError(lines_->path(), line, full_key, WithUnit("a number", unit), DescribeNode(value));
  return *number;
}

double YamlMap::Number(std::string_view key, std::string_view unit) {
  const Entry& e = Require(key, WithUnit("a number", unit));
  return NumberOf(e.value, FullKey(key), e.line, unit);
}

std::optional<double> YamlMap::OptionalNumber(std::string_view key, std::string_view unit) {
  if (!Has(key)) return std::nullopt;
  return Number(key, unit);
}

std::string YamlMap::Text(std::string_view key, std::string_view expected) {
  const Entry& e = Require(key, expected);
  if (!e.value.IsScalar()) Fail(key, expected, DescribeNode(e.value));
  return e.value.Scalar();
}

std::optional<std::string> YamlMap::OptionalText(std::string_view key, std::string_view expected) {
  if (!Has(key)) return std::nullopt;
  return Text(key, expected);
}

YamlMap& YamlMap::Map(std::string_view key) {
  if (const auto it = children_.find(key); it != children_.end()) return *it->second;
  const Entry& e = Require(key, "a map of keys");
  if (!e.value.IsMap()) Fail(key, "a map of keys", DescribeNode(e.value));
  auto child = std::make_unique<YamlMap>(lines_, e.value, FullKey(key) + ".", e.line);
  return *children_.emplace(std::string(key), std::move(child)).first->second;
}

std::vector<YamlMap*> YamlMap::ListOfMaps(std::string_view key, std::size_t count, std::string_view what) {
  const std::string expected = "a list of exactly " + std::to_string(count) + " " + std::string(what);
  const Entry& e = Require(key, expected);
  if (!e.value.IsSequence() || e.value.size() != count) Fail(key, expected, DescribeNode(e.value));
  std::vector<YamlMap*> maps;
  for (std::size_t i = 0; i < count; ++i) {
    const YAML::Node element = e.value[i];
    const std::string name = std::string(key) + "[" + std::to_string(i) + "]";
    const int line = LineOfNode(element) > 0 ? LineOfNode(element) : e.line;
    lines_->Record(FullKey(name), line);
    if (!element.IsMap()) {
      throw MakeInputError(lines_->path(), line, FullKey(name), "a map of keys", DescribeNode(element));
    }
    auto child = std::make_unique<YamlMap>(lines_, element, FullKey(name) + ".", line);
    maps.push_back(children_.emplace(name, std::move(child)).first->second.get());
  }
  return maps;
}

std::vector<double> YamlMap::ListOfNumbers(std::string_view key, std::size_t count, std::string_view unit) {
  const std::string expected = "a list of " + std::to_string(count) + " numbers";
  const Entry& e = Require(key, WithUnit(expected, unit));
  if (!e.value.IsSequence() || e.value.size() != count) Fail(key, WithUnit(expected, unit), DescribeNode(e.value));
  std::vector<double> numbers;
  for (std::size_t i = 0; i < count; ++i) {
    const YAML::Node element = e.value[i];
    numbers.push_back(NumberOf(element, FullKey(key) + "[" + std::to_string(i) + "]",
                               LineOfNode(element) > 0 ? LineOfNode(element) : e.line, unit));
  }
  return numbers;
}

std::vector<std::pair<std::string, std::string>> YamlMap::TextMap(std::string_view key) {
  const Entry& e = Require(key, "a map of texts");
  if (!e.value.IsMap()) Fail(key, "a map of texts", DescribeNode(e.value));
  std::vector<std::pair<std::string, std::string>> texts;
  YamlMap map(lines_, e.value, FullKey(key) + ".", e.line);  // checks for repeated keys
  for (auto it = e.value.begin(); it != e.value.end(); ++it) {
    const auto pair = *it;
    if (!pair.second.IsScalar()) {
      throw MakeInputError(lines_->path(), LineOfNode(pair.first), map.FullKey(pair.first.Scalar()), "a text",
                           DescribeNode(pair.second));
    }
    texts.emplace_back(pair.first.Scalar(), pair.second.Scalar());
  }
  return texts;
}

void YamlMap::RejectUnknown() const {
  for (const Entry& e : entries_) {
    if (!e.used) {
      std::string known;
      std::vector<std::string> listed;
      for (const std::string& k : asked_) {
        if (std::find(listed.begin(), listed.end(), k) != listed.end()) continue;
        listed.push_back(k);
        known += (known.empty() ? "" : ", ") + k;
      }
      throw MakeInputError(lines_->path(), e.line, FullKey(e.key),
                           known.empty() ? std::string("no keys here") : "one of " + known,
                           "an unknown key");
    }
  }
  for (const auto& [name, child] : children_) child->RejectUnknown();
}

}  // namespace quadtune
