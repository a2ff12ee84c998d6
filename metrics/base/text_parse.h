// The line-level rules every text format shares: lines (LF or CRLF), blank-separated tokens
// (spaces and tabs) as views into the text, and locale-free numbers (std::from_chars).
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace rio10 {

inline bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// The lines of `text`, split at '\n' with a trailing '\r' removed; a last line without '\n'
// counts, an empty text has none.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : rest_(text) {}
  // The next line into `line`; false at the end.
  bool Next(std::string_view& line);
  int line_number() const { return line_number_; }  // 1-based number of the last line read

 private:
  std::string_view rest_;
  int line_number_ = 0;
};

// Calls `on_token(std::string_view)` for each run of non-blank characters, left to right.
template <typename OnToken>
void ForEachToken(std::string_view line, OnToken&& on_token) {
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) on_token(line.substr(start, i - start));
  }
}

// The blank-separated tokens of `line` into `tokens` (cleared first; its capacity is reused).
void SplitBlanks(std::string_view line, std::vector<std::string_view>& tokens);
std::vector<std::string_view> SplitBlanks(std::string_view line);

enum class NumberStatus { kOk, kNotANumber, kOutOfRange };

// The whole token as a double, independent of the C locale: std::from_chars (general format,
// correctly rounded), a single leading '+' allowed, "nan"/"inf" as from_chars reads them.
// Overflow is kOutOfRange; underflow gives the correctly rounded tiny value (or 0).
NumberStatus ParseDouble(std::string_view token, double& value);
// ParseDouble when only kOk counts.
std::optional<double> ParseDouble(std::string_view token);

// A non-negative decimal integer of at most 9 digits (ids), digits only.
std::optional<int> ParseNonNegativeInt(std::string_view token);

}  // namespace rio10
