#include "metrics/base/text_parse.h"

#include <locale.h>
#include <charconv>
#include <clocale>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <system_error>

namespace rio10 {

bool LineCursor::Next(std::string_view& line) {
  if (rest_.empty()) return false;
  const std::size_t end = rest_.find('\n');
  line = rest_.substr(0, end);
  rest_.remove_prefix(end == std::string_view::npos ? rest_.size() : end + 1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  ++line_number_;
  return true;
}

void SplitBlanks(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  ForEachToken(line, [&](std::string_view token) { tokens.push_back(token); });
}

std::vector<std::string_view> SplitBlanks(std::string_view line) {
  std::vector<std::string_view> tokens;
  SplitBlanks(line, tokens);
  return tokens;
}

NumberStatus ParseDouble(std::string_view token, double& value) {
  // from_chars does not take a leading '+', which some writers emit; "+-1" stays an error.
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') {
    token.remove_prefix(1);
  }
  const char* first = token.data();
  const char* last = token.data() + token.size();
  const auto [end, ec] = std::from_chars(first, last, value, std::chars_format::general);
  if (end != last || token.empty()) return NumberStatus::kNotANumber;
  if (ec == std::errc::result_out_of_range) {
    // Tells underflow (harmless) from overflow; strtod_l in the "C" locale, not the global one.
    static const locale_t c_locale = ::newlocale(LC_ALL_MASK, "C", nullptr);
    char buffer[128];
    if (token.size() >= sizeof buffer) return NumberStatus::kOutOfRange;
    std::memcpy(buffer, token.data(), token.size());
    buffer[token.size()] = '\0';
    value = ::strtod_l(buffer, nullptr, c_locale);
    return std::isinf(value) ? NumberStatus::kOutOfRange : NumberStatus::kOk;
  }
  if (ec != std::errc()) return NumberStatus::kNotANumber;
  return NumberStatus::kOk;
}

std::optional<double> ParseDouble(std::string_view token) {
  double value = 0;
  if (ParseDouble(token, value) != NumberStatus::kOk) return std::nullopt;
  return value;
}

std::optional<int> ParseNonNegativeInt(std::string_view token) {
  if (token.empty() || token.size() > 9) return std::nullopt;
  int value = 0;
  for (const char c : token) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + (c - '0');
  }
  return value;
}

}  // namespace rio10
