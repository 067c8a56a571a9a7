// Text as valid UTF-8 whatever bytes it was given: each maximal ill-formed subsequence becomes one U+FFFD, as
// Unicode recommends (chapter 3, "U+FFFD Substitution of Maximal Subparts"). Shared by the JSON and HTML writers.
#pragma once

#include <string>
#include <string_view>

namespace quadtune {

/// `text` with every byte sequence that is not well-formed UTF-8 (overlong forms, surrogates, above U+10FFFF,
/// truncated or lone bytes) replaced by U+FFFD; valid text is returned unchanged.
std::string ValidUtf8(std::string_view text);

}  // namespace quadtune
