// The pages (docs/WEB.md). --web DIR is what `node web/build.mjs --outdir DIR` writes (the
// CMake build: build/web): DIR/pages/NAME.html, served at /, /method/ID, /upload, /mine,
// /login, and the bundles DIR/NAME.js and DIR/NAME.css, served at /static/NAME.js|css; the
// favicon; DIR/pages/notfound.html as the 404 page of a browser.
#include <string>
#include <string_view>

#include "metrics/base/file_io.h"
#include "server/http_answers.h"
#include "server/http_request.h"
#include "server/routes.h"
#include "server/server_state.h"

#include "server/http.h"

namespace rio10 {
namespace {

// The pages (web/src/pages) load only /static/<page>.js and .css and call the API: nothing
// inline, nothing from elsewhere, no plugins, no framing.
constexpr const char* kPageCsp =
    "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; "
    "img-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'";

// The favicon: the accent colour of the pages with "10" on it (SVG, served as is).
constexpr std::string_view kFaviconSvg =
    "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 32 32\">"
    "<rect width=\"32\" height=\"32\" rx=\"6\" fill=\"#0072b2\"/>"
    "<text x=\"16\" y=\"22\" font-family=\"Arial,sans-serif\" font-size=\"16\" "
    "font-weight=\"bold\" fill=\"#fff\" text-anchor=\"middle\">10</text></svg>\n";

std::string ReadFileOrEmpty(const std::filesystem::path& path) {
  Expected<std::string> bytes = ReadFile(path);
  return bytes ? std::move(*bytes) : std::string();
}

void Page(const ServerState& state, const std::string& name, httplib::Response& res) {
  if (!state.options.web_dir) {
    SendError(res, 404, "no_pages",
              "this server runs without pages (--no-web, or no built pages next to the "
              "executable and no --web DIR): only the API is served (docs/WEB.md)");
    return;
  }
  const std::string html = ReadFileOrEmpty(*state.options.web_dir / "pages" / (name + ".html"));
  if (html.empty()) {
    SendError(res, 404, "not_found", "page " + name + " is not installed");
    return;
  }
  res.set_header("Content-Security-Policy", kPageCsp);
  res.set_header("Cache-Control", "no-cache");
  res.set_content(html, "text/html; charset=utf-8");
}

void Static(ServerState& state, const httplib::Request& req, httplib::Response& res) {
  const std::string name = req.matches[1];
  const std::string ext = req.matches[2];
  const std::optional<std::filesystem::path>& web_dir = state.options.web_dir;
  if (!web_dir) {
    SendError(res, 404, "no_pages", "this server runs without pages (docs/WEB.md)");
    return;
  }
  const std::filesystem::path file = *web_dir / (name + "." + ext);
  if (!std::filesystem::is_regular_file(file)) {
    SendError(res, 404, "not_found",
              "no bundle " + name + "." + ext + " in --web " + web_dir->string() +
                  " (build it: cmake --build build, or npm run build in web/)");
    return;
  }
  const std::string bytes = ReadFileOrEmpty(file);
  res.set_header("Content-Security-Policy", kPageCsp);
  res.set_header("Cache-Control", "no-cache");
  if (ext != "js") {
    res.set_content(bytes, "text/css");
    return;
  }
  // A text/javascript answer would be brotli-compressed by httplib at quality 11 on every
  // request (~0.4 s for the 200 KB chart bundle): send a type it leaves alone, gzipped here.
  res.set_header("Vary", "Accept-Encoding");
  const std::string gzip = AcceptsGzip(req) ? state.bundle_cache.GzipOf(file, bytes) : "";
  if (!gzip.empty()) res.set_header("Content-Encoding", "gzip");
  res.set_content(gzip.empty() ? bytes : gzip, "application/javascript; charset=utf-8");
}

void Favicon(const httplib::Request&, httplib::Response& res) {
  res.set_header("Content-Security-Policy", kPageCsp);
  res.set_header("Cache-Control", "max-age=86400");
  res.set_content(std::string(kFaviconSvg), "image/svg+xml");
}

}  // namespace

bool SendNotFoundPage(const ServerState& state, const httplib::Request& req,
                      httplib::Response& res) {
  const std::string accept = req.get_header_value("Accept");
  const bool browser = accept.find("text/html") != std::string::npos;
  if (!browser || !state.options.web_dir || req.path.rfind("/api/", 0) == 0) return false;
  const std::string html = ReadFileOrEmpty(*state.options.web_dir / "pages" / "notfound.html");
  if (html.empty()) return false;
  res.status = 404;
  res.set_header("Content-Security-Policy", kPageCsp);
  res.set_header("Cache-Control", "no-cache");
  res.set_content(html, "text/html; charset=utf-8");
  return true;
}

void AddPageRoutes(httplib::Server& http, ServerState& state) {
  const auto page = [&state](const char* name) {
    return
        [&state, name](const httplib::Request&, httplib::Response& res) { Page(state, name, res); };
  };
  http.Get("/", page("leaderboard"));
  http.Get(R"(/method/(\d+))", page("method"));
  for (const char* name : {"upload", "mine", "login"})
    http.Get(std::string("/") + name, page(name));
  http.Get(R"(/static/([a-z][a-z0-9_-]{0,40})\.(js|css))", WithState(state, Static));
  // Browsers ask for /favicon.ico on their own; both answer the SVG.
  http.Get("/favicon.svg", Favicon);
  http.Get("/favicon.ico", Favicon);
}

}  // namespace rio10
