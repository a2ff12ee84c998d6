// The self-contained report page (DIR/report.html of `rio10 eval`, and the retrieval/objects
// reports): one HTML file with inline CSS, the chart bundle built from npm packages
// (web/src/report.entry.js, Chart.js, embedded at build time) and the report document as JSON.
// The page needs no network: its Content-Security-Policy is default-src 'none' and allows only
// the inline script and style by their sha256 hashes.
//
// The report document (docs/FORMATS.md, "Report documents"):
//   {"title": "...", "subtitle": "...", "sections": [
//     {"title": "...", "text": "...", "table": {"columns": [...], "rows": [[...], ...]},
//      "chart": {"kind": "line", "x_label": "...", "y_label": "...", "x_min": 0, "x_max": 0.25,
//                "y_min": 0, "y_max": 1, "series": [{"name": "...", "x": [...], "y": [...]}]}},
//     {"title": "...", "chart": {"kind": "bar", "x_label": "...", "y_label": "...",
//                "categories": [...], "series": [{"name": "...", "values": [...]}]}}]}
// Every field but "sections" is optional; a section may have any of text, table and chart.
// Strings from users (method names) are inserted as text by the page, never as markup.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "metrics/base/expected.h"

namespace rio10 {

// The whole page. The document is embedded with `<`, `>`, `&`, U+2028 and U+2029 escaped, so no
// string in it can end the <script> element; invalid UTF-8 in strings is replaced by U+FFFD.
// Does not validate the document's shape: the page shows what it can and names what it can't.
std::string RenderReportHtml(const nlohmann::json& document);

// `value` as compact JSON that is safe as the text of a <script type="application/json"> element
// in HTML (and inside JS source): `<`, `>`, `&`, U+2028, U+2029 become \u escapes, invalid UTF-8
// becomes U+FFFD. JSON.parse of the element's textContent gives back `value`.
std::string JsonForScriptElement(const nlohmann::json& value);

// Writes RenderReportHtml(document) to `path` atomically (metrics/base/file_io.h).
Status WriteReportHtml(const std::filesystem::path& path, const nlohmann::json& document);

}  // namespace rio10
