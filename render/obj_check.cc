#include "render/obj_check.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstddef>
#include <string>
#include <system_error>
#include <vector>

namespace rio10 {
namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Splits `line` at blanks into `words` (cleared first; reused so no line allocates).
void SplitWords(std::string_view line, std::vector<std::string_view>& words) {
  words.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
}

// The line as quoted in messages: up to 120 characters, trailing blanks dropped.
std::string Shown(std::string_view line) {
  std::string shown(line.substr(0, 120));
  while (!shown.empty() && IsBlank(shown.back())) shown.pop_back();
  return shown;
}

bool IsNumber(std::string_view word) {
  double value = 0;
  const char* begin = word.data();
  if (!word.empty() && word[0] == '+') ++begin;  // from_chars does not take a leading '+'
  const auto [ptr, ec] = std::from_chars(begin, word.data() + word.size(), value);
  return ec == std::errc() && ptr == word.data() + word.size();
}

bool ParseIndex(std::string_view word, long long& out) {
  if (word.empty()) return false;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), out);
  return ec == std::errc() && ptr == word.data() + word.size();
}

// The largest positive index of one kind (v, vt or vn) and the first line that used it; positive
// indices are checked against the final counts, so a face may precede its vertices.
struct MaxIndex {
  long long value = 0;
  int line = 0;
  std::string_view text;
};

constexpr std::array<const char*, 3> kKindNames = {"vertex", "texture coordinate", "normal"};
constexpr std::array<const char*, 3> kKindLines = {"v", "vt", "vn"};

}  // namespace

Status CheckObjText(std::string_view text, const std::string& file) {
  std::array<long long, 3> counts = {0, 0, 0};  // v, vt, vn lines so far
  std::array<MaxIndex, 3> max_index;
  long long faces = 0;
  int line_no = 0;
  std::size_t pos = 0;
  std::vector<std::string_view> words;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    SplitWords(line, words);
    if (words.empty()) continue;
    const std::string_view keyword = words[0];
    auto fail = [&](const std::string& what) -> Status {
      return Error{file + ": line " + std::to_string(line_no) + ": " + what + ": '" + Shown(line) +
                   "'"};
    };
    const std::size_t values = words.size() - 1;
    if (keyword == "v" || keyword == "vt" || keyword == "vn") {
      const int kind = keyword == "v" ? 0 : keyword == "vt" ? 1 : 2;
      const std::size_t lo = kind == 1 ? 1 : 3, hi = kind == 0 ? 7 : 3;
      if (values < lo || values > hi) {
        return fail(
            std::string(keyword) + " needs " +
            (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
            " numbers, found " + std::to_string(values) + " (truncated file?)");
      }
      for (std::size_t i = 1; i < words.size(); ++i) {
        if (!IsNumber(words[i])) {
          return fail("expected a number, found '" + std::string(words[i].substr(0, 40)) + "'");
        }
      }
      ++counts[kind];
    } else if (keyword == "f") {
      if (values < 3) {
        return fail("a face needs at least 3 corners, found " + std::to_string(values) +
                    " (truncated file?)");
      }
      int form = -1;  // bit 0: has vt, bit 1: has vn
      for (std::size_t i = 1; i < words.size(); ++i) {
        const std::string_view corner = words[i];
        std::array<std::string_view, 3> parts{};
        std::size_t part = 0, start = 0;
        bool too_many = false;
        for (std::size_t k = 0; k <= corner.size(); ++k) {
          if (k == corner.size() || corner[k] == '/') {
            if (part == 3) {
              too_many = true;
              break;
            }
            parts[part++] = corner.substr(start, k - start);
            start = k + 1;
          }
        }
        std::string quoted(1, '\'');  // built by appending: GCC 12 misreports "'" + s (-Wrestrict)
        quoted.append(corner.substr(0, 40)).push_back('\'');
        if (too_many) return fail("face corner " + quoted + " has more than 3 indices");
        if (part == 2 && parts[1].empty()) {
          return fail("face corner " + quoted + " ends in '/' (truncated file?)");
        }
        const int this_form = (part >= 2 && !parts[1].empty() ? 1 : 0) | (part == 3 ? 2 : 0);
        if (part == 3 && parts[2].empty()) {
          return fail("face corner " + quoted + " ends in '/' (truncated file?)");
        }
        if (form >= 0 && this_form != form) {
          return fail("face corner " + quoted +
                      " has another v/vt/vn form than the first corner of the line (truncated "
                      "file?)");
        }
        form = this_form;
        for (int kind = 0; kind < 3; ++kind) {
          const std::string_view word = parts[kind];
          if (static_cast<std::size_t>(kind) >= part || word.empty()) continue;
          long long index = 0;
          if (!ParseIndex(word, index)) {
            return fail(std::string(kKindNames[kind]) + " index '" +
                        std::string(word.substr(0, 40)) + "' of face corner " + quoted +
                        " is not an integer");
          }
          if (index == 0)
            return fail(std::string(kKindNames[kind]) + " index 0 (OBJ counts from 1)");
          if (index < 0) {
            if (-index > counts[kind]) {
              return fail("relative " + std::string(kKindNames[kind]) + " index " +
                          std::to_string(index) + " reaches before the first " + kKindLines[kind] +
                          " line (" + std::to_string(counts[kind]) + " so far)");
            }
          } else if (index > max_index[kind].value) {
            max_index[kind] = {index, line_no, line};
          }
        }
      }
      ++faces;
    }
  }
  for (int kind = 0; kind < 3; ++kind) {
    const MaxIndex& m = max_index[kind];
    if (m.value > counts[kind]) {
      return Error{file + ": line " + std::to_string(m.line) + ": " + kKindNames[kind] + " index " +
                   std::to_string(m.value) + " out of range (" + std::to_string(counts[kind]) +
                   " " + kKindLines[kind] + " lines): '" + Shown(m.text) + "'"};
    }
  }
  if (counts[0] == 0) {
    return Error{file + ": no vertices (no 'v' lines in " + std::to_string(line_no) +
                 " lines): not an OBJ mesh or an empty file"};
  }
  if (faces == 0) {
    return Error{file + ": " + std::to_string(counts[0]) +
                 " vertices but no faces (no 'f' lines): truncated file?"};
  }
  return OkStatus();
}

}  // namespace rio10
