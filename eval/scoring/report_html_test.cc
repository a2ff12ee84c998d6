#include "eval/scoring/report_html.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kDataOpen[] = "<script type=\"application/json\" id=\"rio10-report\">";

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + 1)) {
    ++count;
  }
  return count;
}

// The text of the embedded document element, as the browser's parser sees it: everything up
// to the first "</script" (script data ends there, whatever the JSON inside says).
std::string EmbeddedData(const std::string& page) {
  const std::size_t begin = page.find(kDataOpen);
  EXPECT_NE(begin, std::string::npos);
  const std::size_t data_begin = begin + sizeof(kDataOpen) - 1;
  return page.substr(data_begin, page.find("</script", data_begin) - data_begin);
}

nlohmann::json Document(const std::string& method) {
  return {{"title", "Val results for " + method},
          {"subtitle", "fixture"},
          {"sections",
           {{{"title", "Summary"},
             {"table",
              {{"columns", {"method", "DCRE(0.05)"}},
               {"rows", nlohmann::json::array({nlohmann::json::array({method, 0.5}),
                                               nlohmann::json::array({"b", nullptr})})}}}},
            {{"title", "Cumulative DCRE"},
             {"chart",
              {{"kind", "line"},
               {"x_min", 0},
               {"x_max", 0.25},
               {"series", {{{"name", method}, {"x", {0, 0.1, 0.2}}, {"y", {0, 0.5, 1}}}}}}}}}}};
}

TEST(RenderReportHtml, EmbedsTheDocumentSoItParsesBackUnchanged) {
  const nlohmann::json document = Document("Active Search");
  ASSERT_TRUE(document["sections"][0]["table"]["rows"].is_array());
  const std::string page = RenderReportHtml(document);
  EXPECT_EQ(nlohmann::json::parse(EmbeddedData(page)), document);
  EXPECT_THAT(page, HasSubstr("<!DOCTYPE html>"));
  EXPECT_THAT(page, HasSubstr("<title>Val results for Active Search</title>"));
}

TEST(RenderReportHtml, ScriptEndInAStringCannotLeaveTheDataElement) {
  const std::string method = "</script><script>alert(1)</script><!--";
  const nlohmann::json document = Document(method);
  const std::string page = RenderReportHtml(document);
  // Exactly two elements end: the data element and the bundle.
  EXPECT_EQ(Count(page, "</script"), 2u);
  EXPECT_EQ(Count(page, "<script"), 2u);
  EXPECT_THAT(page, Not(HasSubstr("<!--")));
  const std::string data = EmbeddedData(page);
  EXPECT_THAT(data, HasSubstr("\\u003c/script\\u003e\\u003cscript\\u003ealert(1)"));
  EXPECT_EQ(nlohmann::json::parse(data)["sections"][0]["table"]["rows"][0][0], method);
  // The title element escapes it as HTML text.
  EXPECT_THAT(page, HasSubstr("<title>Val results for &lt;/script&gt;&lt;script&gt;alert(1)"));
}

TEST(RenderReportHtml, MarkupInStringsIsEscapedAndAmpersandsToo) {
  const std::string method = "<img src=x onerror=alert(1)> & co";
  const std::string page = RenderReportHtml(Document(method));
  EXPECT_THAT(page, Not(HasSubstr("<img")));
  EXPECT_THAT(page, Not(HasSubstr("onerror=alert(1)>")));
  const std::string data = EmbeddedData(page);
  EXPECT_THAT(data, HasSubstr("\\u003cimg src=x onerror=alert(1)\\u003e \\u0026 co"));
  EXPECT_EQ(data.find_first_of("<>&"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(data)["title"], "Val results for " + method);
}

TEST(JsonForScriptElement, EscapesLineAndParagraphSeparatorsAndKeepsOtherUnicode) {
  const nlohmann::json value = {{"name", "a\u2028b\u2029c \u00e9\u6f22"}};
  const std::string json = JsonForScriptElement(value);
  EXPECT_EQ(json, "{\"name\":\"a\\u2028b\\u2029c \u00e9\u6f22\"}");
  EXPECT_EQ(nlohmann::json::parse(json), value);
}

TEST(JsonForScriptElement, ReplacesInvalidUtf8InsteadOfThrowing) {
  const nlohmann::json value = {{"name", std::string("bad \xff\xfe byte")}};
  std::string json;
  ASSERT_NO_THROW(json = JsonForScriptElement(value));
  EXPECT_EQ(nlohmann::json::parse(json)["name"], "bad \ufffd\ufffd byte");
}

TEST(RenderReportHtml, InvalidUtf8TitleIsReplacedToo) {
  nlohmann::json document = Document("m");
  document["title"] = std::string("t\xc3(");
  const std::string page = RenderReportHtml(document);
  EXPECT_THAT(page, HasSubstr("<title>t\ufffd(</title>"));
}

TEST(RenderReportHtml, HasAContentSecurityPolicyWithoutNetworkOrUnsafeInlineScript) {
  const std::string page = RenderReportHtml(Document("m"));
  const std::regex csp_meta("<meta http-equiv=\"Content-Security-Policy\" content=\"([^\"]*)\">");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(page, match, csp_meta));
  const std::string csp = match[1];
  EXPECT_THAT(csp, HasSubstr("default-src 'none'"));
  EXPECT_TRUE(std::regex_search(csp, std::regex("script-src 'sha256-[A-Za-z0-9+/]{43}='(;|$)")))
      << csp;
  EXPECT_TRUE(std::regex_search(csp, std::regex("style-src 'sha256-[A-Za-z0-9+/]{43}='(;|$)")))
      << csp;
  EXPECT_THAT(csp, HasSubstr("img-src data:"));
  EXPECT_THAT(csp, Not(HasSubstr("unsafe")));
  EXPECT_THAT(csp, Not(HasSubstr("http")));
  // The CSP comes before any script or style, or it would not cover them.
  EXPECT_LT(page.find("Content-Security-Policy"), page.find("<style>"));
  EXPECT_LT(page.find("Content-Security-Policy"), page.find("<script"));
}

TEST(RenderReportHtml, InlinesTheChartBundleAndStyleWithoutExternalReferences) {
  const std::string page = RenderReportHtml(Document("m"));
  EXPECT_THAT(page, HasSubstr("Chart.js v4"));   // the library's licence notice
  EXPECT_THAT(page, HasSubstr("rio10-report"));  // the bundle reads the data element
  EXPECT_THAT(page, HasSubstr(".rio10-table"));  // report.css
  EXPECT_GT(page.size(), 100'000u);
  EXPECT_THAT(page, Not(HasSubstr("<script src")));
  EXPECT_THAT(page, Not(HasSubstr("<link")));
}

// The embedded chunks (cmake/EmbedFile.cmake, several raw literals for the ~200 kB bundle)
// join back into the esbuild output byte for byte.
TEST(RenderReportHtml, InlinesTheBundleExactlyAsBuilt) {
  const std::filesystem::path bundle = testing::BinaryDir() / "web" / "report.js";
  const std::filesystem::path style = testing::BinaryDir() / "web" / "report.css";
  ASSERT_TRUE(std::filesystem::exists(bundle)) << bundle << " (run through ctest)";
  const std::string page = RenderReportHtml(Document("m"));
  const std::string script = testing::ReadTextFile(bundle);
  EXPECT_GT(script.size(), 60'000u);  // more than one chunk
  EXPECT_THAT(page, HasSubstr("<script>" + script + "</script>"));
  EXPECT_THAT(page, HasSubstr("<style>" + testing::ReadTextFile(style) + "</style>"));
  EXPECT_THAT(
      page, HasSubstr("script-src " + testing::ReadTextFile(testing::BinaryDir() / "web" / "report.js.sha256")));
}

TEST(RenderReportHtml, ADocumentWithoutTitleOrObjectShapeStillGivesAPage) {
  EXPECT_THAT(RenderReportHtml(nlohmann::json::array()), HasSubstr("<title>rio10 report</title>"));
  EXPECT_THAT(RenderReportHtml({{"sections", nlohmann::json::array()}}),
              HasSubstr("<title>rio10 report</title>"));
}

TEST(WriteReportHtml, WritesThePageAndReportsAnUnwritablePath) {
  const testing::TempDir dir;
  const nlohmann::json document = Document("m");
  const std::filesystem::path path = dir / "out" / "report.html";
  ASSERT_TRUE(WriteReportHtml(path, document)) << WriteReportHtml(path, document).message();
  EXPECT_EQ(testing::ReadTextFile(path), RenderReportHtml(document));

  std::ofstream(dir / "a_file") << "x";
  const Status status = WriteReportHtml(dir / "a_file" / "report.html", document);
  EXPECT_FALSE(status);
}

}  // namespace
}  // namespace rio10
