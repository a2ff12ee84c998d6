// UTF-8 validation, the one rule for every boundary where text enters (uploads, form fields,
// URLs, pose-file lines, JSON answers): well-formed per RFC 3629, so no overlong forms, no
// surrogates (U+D800-U+DFFF) and nothing above U+10FFFF.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rio10 {

// The length (1-4) of the well-formed UTF-8 sequence starting at text[at], or 0 when none
// starts there (a stray continuation byte, an overlong form, a surrogate, a truncated tail).
std::size_t Utf8SequenceLength(std::string_view text, std::size_t at);

bool IsValidUtf8(std::string_view text);

// `text` with every byte that is not part of a well-formed sequence replaced by U+FFFD.
std::string ValidUtf8(std::string_view text);

}  // namespace rio10
