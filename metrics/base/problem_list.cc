#include "metrics/base/problem_list.h"

namespace rio10 {
namespace {

// The length of the UTF-8 sequence `lead` starts (0: not a lead byte of a valid sequence).
std::size_t SequenceLength(unsigned char lead) {
  if (lead < 0x80) return 1;
  if ((lead & 0xE0) == 0xC0 && lead >= 0xC2) return 2;
  if ((lead & 0xF0) == 0xE0) return 3;
  if ((lead & 0xF8) == 0xF0 && lead <= 0xF4) return 4;
  return 0;
}

}  // namespace

std::string Quoted(std::string_view text, char quote) {
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back(quote);
  out.append(text);
  out.push_back(quote);
  return out;
}

std::string SanitizedUtf8(std::string_view text, std::size_t max_chars) {
  std::string out;
  out.reserve(std::min(text.size(), max_chars) + 3);
  std::size_t chars = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    if (chars == max_chars) {
      out += "...";
      return out;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t length = SequenceLength(c);
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) {
      valid = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    }
    if (valid && length == 1 && (c < 0x20 || c == 0x7F) && c != '\t') valid = false;
    if (valid) {
      out.append(text.substr(i, length));
      i += length;
    } else {
      out += '?';
      i += 1;
    }
    ++chars;
  }
  return out;
}
}  // namespace rio10
