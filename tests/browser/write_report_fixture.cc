// Test helper for tests/browser/report_page_test.mjs: writes the report page of a report document.
// Usage: write_report_fixture DOCUMENT.json OUT.html
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "eval/scoring/report_html.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DOCUMENT.json OUT.html\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "%s: cannot open\n", argv[1]);
    return 1;
  }
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json document =
      nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded()) {
    std::fprintf(stderr, "%s: not valid JSON\n", argv[1]);
    return 1;
  }
  const rio10::Status written = rio10::WriteReportHtml(argv[2], document);
  if (!written) {
    std::fprintf(stderr, "%s\n", written.message().c_str());
    return 1;
  }
  return 0;
}
