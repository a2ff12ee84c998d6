// The rules every file check shares for the problems it reports: the offending text quoted as
// valid UTF-8 of at most N characters, and a list capped at N entries whose overflow is still
// counted (docs/FORMATS.md "Problems").
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rio10 {

// `text` as valid UTF-8 of at most `max_chars` code points, "..." appended when cut (never
// inside a character); invalid bytes and control characters but tab become '?', so every
// message can go into JSON as is.
std::string SanitizedUtf8(std::string_view text, std::size_t max_chars);

// `text` between two `quote` characters. Built by appending: GCC 12 at -O3 reports a false
// -Wrestrict on `"'" + std::string(...)`, so messages quote through here.
std::string Quoted(std::string_view text, char quote = '"');

// Keeps the first `max_kept` problems in `kept`; the rest are only counted in `dropped` and,
// when errors, in `errors_dropped`. Problem needs an `int line` member.
template <typename Problem>
class CappedProblems {
 public:
  CappedProblems(std::vector<Problem>& kept, std::size_t& dropped, std::size_t& errors_dropped,
                 std::size_t max_kept)
      : kept_(kept), dropped_(dropped), errors_dropped_(errors_dropped), max_kept_(max_kept) {}

  // True when one more problem fits; otherwise counts it as dropped. Lets callers skip
  // building the strings of a problem nobody will see.
  bool Admit(bool is_error) {
    if (kept_.size() < max_kept_) return true;
    Drop(is_error);
    return false;
  }
  void Add(Problem problem, bool is_error) {
    if (Admit(is_error)) kept_.push_back(std::move(problem));
  }
  // Inserts after the problems of lines <= problem.line; the last one drops out when over.
  template <typename IsError>
  void InsertByLine(Problem problem, IsError&& is_error) {
    const auto at = std::upper_bound(kept_.begin(), kept_.end(), problem.line,
                                     [](int line, const Problem& p) { return line < p.line; });
    kept_.insert(at, std::move(problem));
    if (kept_.size() > max_kept_) {
      Drop(is_error(kept_.back()));
      kept_.pop_back();
    }
  }

 private:
  void Drop(bool is_error) {
    ++dropped_;
    if (is_error) ++errors_dropped_;
  }
  std::vector<Problem>& kept_;
  std::size_t& dropped_;
  std::size_t& errors_dropped_;
  std::size_t max_kept_;
};

}  // namespace rio10
