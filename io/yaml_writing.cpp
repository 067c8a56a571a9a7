#include "io/yaml_writing.hpp"

#include <vector>

namespace quadtune {
namespace {

constexpr const char* kPlaceholder = "QUADTUNE_FOLDED_TEXT_PLACEHOLDER";
constexpr std::size_t kWidth = 100;

// A folded block reads back as its lines joined by single spaces: exact for one-line texts with
// single spaces between words and printable characters only.
bool Foldable(const std::string& text) {
  if (text.size() <= kWidth || text.front() == ' ' || text.back() == ' ') return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) return false;
    if (c == ' ' && text[i + 1] == ' ') return false;
  }
  return true;
}

std::vector<std::string> Wrap(const std::string& text) {
  std::vector<std::string> lines;
  std::string_view rest = text;
  while (rest.size() > kWidth) {
    std::size_t cut = rest.rfind(' ', kWidth);
    if (cut == std::string_view::npos) cut = rest.find(' ', kWidth);
    if (cut == std::string_view::npos) break;
    lines.emplace_back(rest.substr(0, cut));
    rest.remove_prefix(cut + 1);
  }
  lines.emplace_back(rest);
  return lines;
}

}  // namespace

void EmitText(YAML::Emitter& out, const char* key, const std::string& text) {
  out << YAML::Key << key << YAML::Value;
  if (Foldable(text)) {
    out << kPlaceholder;
  } else {
    out << YAML::DoubleQuoted << text;
  }
}

std::string ReplaceFoldedText(std::string document, const char* key, const std::string& text) {
  const std::string line = std::string(key) + ": " + kPlaceholder;
  const std::size_t at = document.find(line);
  if (at == std::string::npos) return document;
  std::string block = std::string(key) + ": >-";
  for (const std::string& l : Wrap(text)) block += "\n  " + l;
  document.replace(at, line.size(), block);
  return document;
}

}  // namespace quadtune
