#include "render/obj_check.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstddef>
#include <string>
#include <system_error>
#include <vector>

#include "metrics/base/problem_list.h"
#include "metrics/base/text_parse.h"

namespace rio10 {
namespace {

bool IsObjBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Splits `line` at blanks into `words` (cleared first; reused so no line allocates).
void SplitWords(std::string_view line, std::vector<std::string_view>& words) {
  words.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsObjBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !IsObjBlank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
}

// The line as quoted in messages: up to 120 characters, trailing blanks dropped.
std::string Shown(std::string_view line) {
  std::string shown(line.substr(0, 120));
  while (!shown.empty() && IsObjBlank(shown.back())) shown.pop_back();
  return shown;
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

// The line checks in file order, then the totals (indices against the final counts).
class ObjChecker {
 public:
  explicit ObjChecker(const std::string& file) : file_(file) {}

  Status Line(std::string_view line, int line_no) {
    line_ = line;
    line_no_ = line_no;
    if (const std::size_t hash = line_.find('#'); hash != std::string_view::npos) {
      line_ = line_.substr(0, hash);
    }
    SplitWords(line_, words_);
    if (words_.empty()) return OkStatus();
    const std::string_view keyword = words_[0];
    if (keyword == "v" || keyword == "vt" || keyword == "vn") {
      return VertexLine(keyword == "v" ? 0 : keyword == "vt" ? 1 : 2);
    }
    if (keyword == "f") return FaceLine();
    return OkStatus();
  }

  Status Finish(int lines) const {
    for (int kind = 0; kind < 3; ++kind) {
      const MaxIndex& m = max_index_[kind];
      if (m.value > counts_[kind]) {
        return Error{file_ + ": line " + std::to_string(m.line) + ": " + kKindNames[kind] +
                     " index " + std::to_string(m.value) + " out of range (" +
                     std::to_string(counts_[kind]) + " " + kKindLines[kind] + " lines): '" +
                     Shown(m.text) + "'"};
      }
    }
    if (counts_[0] == 0) {
      return Error{file_ + ": no vertices (no 'v' lines in " + std::to_string(lines) +
                   " lines): not an OBJ mesh or an empty file"};
    }
    if (faces_ == 0) {
      return Error{file_ + ": " + std::to_string(counts_[0]) +
                   " vertices but no faces (no 'f' lines): truncated file?"};
    }
    return OkStatus();
  }

 private:
  Error Fail(const std::string& what) const {
    return Error{file_ + ": line " + std::to_string(line_no_) + ": " + what + ": '" + Shown(line_) +
                 "'"};
  }

  Status VertexLine(int kind) {
    const std::size_t values = words_.size() - 1;
    const std::size_t lo = kind == 1 ? 1 : 3, hi = kind == 0 ? 7 : 3;
    if (values < lo || values > hi) {
      return Fail(
          std::string(words_[0]) + " needs " +
          (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
          " numbers, found " + std::to_string(values) + " (truncated file?)");
    }
    for (std::size_t i = 1; i < words_.size(); ++i) {
      if (!ParseDouble(words_[i])) {
        return Fail("expected a number, found '" + std::string(words_[i].substr(0, 40)) + "'");
      }
    }
    ++counts_[kind];
    return OkStatus();
  }

  Status FaceLine() {
    const std::size_t values = words_.size() - 1;
    if (values < 3) {
      return Fail("a face needs at least 3 corners, found " + std::to_string(values) +
                  " (truncated file?)");
    }
    int form = -1;  // bit 0: has vt, bit 1: has vn
    for (std::size_t i = 1; i < words_.size(); ++i) {
      if (Status corner = FaceCorner(words_[i], form); !corner.ok()) return corner;
    }
    ++faces_;
    return OkStatus();
  }

  // One v, v/vt, v//vn or v/vt/vn corner; all corners of a line share the first one's form.
  Status FaceCorner(std::string_view corner, int& form) {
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
    const std::string quoted = Quoted(corner.substr(0, 40), '\'');
    if (too_many) return Fail("face corner " + quoted + " has more than 3 indices");
    if (part == 2 && parts[1].empty()) {
      return Fail("face corner " + quoted + " ends in '/' (truncated file?)");
    }
    const int this_form = (part >= 2 && !parts[1].empty() ? 1 : 0) | (part == 3 ? 2 : 0);
    if (part == 3 && parts[2].empty()) {
      return Fail("face corner " + quoted + " ends in '/' (truncated file?)");
    }
    if (form >= 0 && this_form != form) {
      return Fail("face corner " + quoted +
                  " has another v/vt/vn form than the first corner of the line (truncated "
                  "file?)");
    }
    form = this_form;
    for (int kind = 0; kind < 3; ++kind) {
      const std::string_view word = parts[kind];
      if (static_cast<std::size_t>(kind) >= part || word.empty()) continue;
      if (Status index = CornerIndex(kind, word, quoted); !index.ok()) return index;
    }
    return OkStatus();
  }

  Status CornerIndex(int kind, std::string_view word, const std::string& quoted) {
    long long index = 0;
    if (!ParseIndex(word, index)) {
      return Fail(std::string(kKindNames[kind]) + " index '" + std::string(word.substr(0, 40)) +
                  "' of face corner " + quoted + " is not an integer");
    }
    if (index == 0) return Fail(std::string(kKindNames[kind]) + " index 0 (OBJ counts from 1)");
    if (index < 0) {
      if (-index > counts_[kind]) {
        return Fail("relative " + std::string(kKindNames[kind]) + " index " +
                    std::to_string(index) + " reaches before the first " + kKindLines[kind] +
                    " line (" + std::to_string(counts_[kind]) + " so far)");
      }
    } else if (index > max_index_[kind].value) {
      max_index_[kind] = {index, line_no_, line_};
    }
    return OkStatus();
  }

  const std::string& file_;
  std::array<long long, 3> counts_ = {0, 0, 0};  // v, vt, vn lines so far
  std::array<MaxIndex, 3> max_index_;
  long long faces_ = 0;
  std::vector<std::string_view> words_;
  std::string_view line_;
  int line_no_ = 0;
};

}  // namespace

Status CheckObjText(std::string_view text, const std::string& file) {
  ObjChecker checker(file);
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line_no;
    if (Status line = checker.Line(text.substr(pos, end - pos), line_no); !line.ok()) return line;
    pos = end + 1;
  }
  return checker.Finish(line_no);
}

}  // namespace rio10
