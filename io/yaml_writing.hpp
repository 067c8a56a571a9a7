// Small helpers shared by the YAML writers (airframe and gains files).
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

namespace quadtune {

/// Emits `key: text` so that it reads back exactly. A long one-line text becomes a folded block
/// (>-) wrapped at ~100 columns by ReplaceFoldedText() on the finished document.
void EmitText(YAML::Emitter& out, const char* key, const std::string& text);

/// Puts the folded block of `text` in place of the placeholder EmitText() wrote for `key`.
std::string ReplaceFoldedText(std::string document, const char* key, const std::string& text);

}  // namespace quadtune
