#include "metrics/base/problem_list.h"

#include "metrics/base/utf8.h"

namespace rio10 {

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
    const std::size_t length = Utf8SequenceLength(text, i);
    bool valid = length > 0;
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
