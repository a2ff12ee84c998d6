// Test helper for tests/browser/report_page_test.mjs: writes the report page of a report document.
// Usage: write_report_fixture DOCUMENT.json OUT.html
#include <cstdio>
#include <nlohmann/json.hpp>

#include "eval/scoring/report_html.h"
#include "metrics/base/file_io.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DOCUMENT.json OUT.html\n", argv[0]);
    return 2;
  }
  const rio10::Expected<std::string> text = rio10::ReadFile(argv[1]);
  if (!text) {
    std::fprintf(stderr, "%s\n", text.message().c_str());
    return 1;
  }
  const nlohmann::json document = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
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
