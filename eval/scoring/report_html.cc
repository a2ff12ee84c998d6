#include "eval/scoring/report_html.h"

#include <cstddef>
#include <string_view>

#include "metrics/base/embedded_text.h"
#include "metrics/base/file_io.h"

// Generated at build time by cmake/EmbedFile.cmake from the esbuild outputs of
// web/src/report.entry.js (see eval/CMakeLists.txt): the script, its style, and their
// Content-Security-Policy source expressions ('sha256-...').
namespace rio10::report_assets {
extern const std::string_view kScript[];
extern const std::size_t kScriptChunkCount;
extern const std::size_t kScriptSize;
extern const std::string_view kScriptHash[];
extern const std::size_t kScriptHashChunkCount;
extern const std::size_t kScriptHashSize;
extern const std::string_view kStyle[];
extern const std::size_t kStyleChunkCount;
extern const std::size_t kStyleSize;
extern const std::string_view kStyleHash[];
extern const std::size_t kStyleHashChunkCount;
extern const std::size_t kStyleHashSize;
}  // namespace rio10::report_assets

namespace rio10 {
namespace {

std::string EscapeHtmlText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string PageTitle(const nlohmann::json& document) {
  if (document.is_object()) {
    const auto title = document.find("title");
    if (title != document.end() && title->is_string() &&
        !title->get_ref<const std::string&>().empty()) {
      // Round trip through dump() so invalid UTF-8 becomes U+FFFD, as in the embedded JSON.
      return nlohmann::json::parse(
                 title->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace))
          .get<std::string>();
    }
  }
  return "rio10 report";
}

}  // namespace

std::string JsonForScriptElement(const nlohmann::json& value) {
  const std::string json =
      value.dump(-1, ' ', /*ensure_ascii=*/false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(json.size() + json.size() / 16);
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    // These occur only inside JSON strings, where a \u escape means the same character.
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else if (c == '\xE2' && i + 2 < json.size() && json[i + 1] == '\x80' &&
               (json[i + 2] == '\xA8' || json[i + 2] == '\xA9')) {
      out += json[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";  // line/paragraph separators
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

std::string RenderReportHtml(const nlohmann::json& document) {
  namespace assets = report_assets;
  const std::string csp = "default-src 'none'; script-src " +
                          JoinEmbeddedChunks(assets::kScriptHash, assets::kScriptHashChunkCount) +
                          "; style-src " +
                          JoinEmbeddedChunks(assets::kStyleHash, assets::kStyleHashChunkCount) +
                          "; img-src data:; base-uri 'none'; form-action 'none'";
  const std::string data = JsonForScriptElement(document);
  std::string page;
  page.reserve(assets::kScriptSize + assets::kStyleSize + data.size() + 2048);
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += "<meta http-equiv=\"Content-Security-Policy\" content=\"" + csp + "\">\n";
  page += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  page += "<meta name=\"referrer\" content=\"no-referrer\">\n";
  page += "<title>" + EscapeHtmlText(PageTitle(document)) + "</title>\n<style>";
  AppendEmbeddedChunks(assets::kStyle, assets::kStyleChunkCount, page);
  page +=
      "</style>\n</head>\n<body>\n<main id=\"rio10-main\"><noscript><p>This report draws its "
      "tables and charts with JavaScript. The data is in this file as JSON (element "
      "#rio10-report).</p></noscript></main>\n";
  page += "<script type=\"application/json\" id=\"rio10-report\">" + data + "</script>\n<script>";
  AppendEmbeddedChunks(assets::kScript, assets::kScriptChunkCount, page);
  page += "</script>\n</body>\n</html>\n";
  return page;
}

Status WriteReportHtml(const std::filesystem::path& path, const nlohmann::json& document) {
  return WriteFileAtomically(path, RenderReportHtml(document));
}

}  // namespace rio10
