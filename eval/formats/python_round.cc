#include "eval/formats/python_round.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace rio10 {

double PythonRound(double x, int ndigits) {
  if (ndigits < 0 || ndigits > 15) throw std::invalid_argument("PythonRound: ndigits 0..15");
  if (!std::isfinite(x)) return x;
  // Up to 309 integer digits + sign + point + 15 decimals. glibc formats the exact binary
  // value and rounds it in the current (round-to-nearest-even) mode: CPython's algorithm.
  char buffer[400];
  const int n = std::snprintf(buffer, sizeof buffer, "%.*f", ndigits, x);
  if (n <= 0 || n >= static_cast<int>(sizeof buffer)) throw std::logic_error("PythonRound");
  return std::strtod(buffer, nullptr);
}

std::string PythonFloatRepr(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (x == 0) return std::signbit(x) ? "-0.0" : "0.0";
  // Shortest round-trip digits in scientific form: "d.ddde[+-]XX".
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer - 1, std::fabs(x),
                                    std::chars_format::scientific);
  if (result.ec != std::errc()) throw std::logic_error("PythonFloatRepr");
  *result.ptr = '\0';
  // Split "d.ddde[+-]XX" into the digit string and the exponent (value = d.ddd * 10^exponent).
  std::string digits;
  const char* p = buffer;
  for (; p < result.ptr && *p != 'e'; ++p) {
    if (*p != '.') digits.push_back(*p);
  }
  const int exponent = std::atoi(p + 1);
  const int decpt = exponent + 1;  // digits before the point
  const int n_digits = static_cast<int>(digits.size());
  std::string out;
  if (x < 0) out.push_back('-');
  if (decpt > 16 || decpt < -3) {  // CPython float_repr_style 'short', format code 'r'
    out.push_back(digits[0]);
    if (n_digits > 1) {
      out.push_back('.');
      out.append(digits, 1, std::string::npos);
    }
    char exp_text[16];
    std::snprintf(exp_text, sizeof exp_text, "e%c%02d", exponent < 0 ? '-' : '+',
                  std::abs(exponent));
    out.append(exp_text);
  } else if (decpt <= 0) {
    out.append("0.");
    out.append(static_cast<std::size_t>(-decpt), '0');
    out.append(digits);
  } else if (n_digits <= decpt) {
    out.append(digits);
    out.append(static_cast<std::size_t>(decpt - n_digits), '0');
    out.append(".0");
  } else {
    out.append(digits, 0, static_cast<std::size_t>(decpt));
    out.push_back('.');
    out.append(digits, static_cast<std::size_t>(decpt), std::string::npos);
  }
  return out;
}

std::string PythonRoundRepr(double x, int ndigits) {
  return PythonFloatRepr(PythonRound(x, ndigits));
}

}  // namespace rio10
