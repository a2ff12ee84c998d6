#include "server/http_request.h"

#include "server/http.h"

namespace rio10 {

std::map<std::string, std::string> ParseCookies(const httplib::Request& req) {
  std::map<std::string, std::string> cookies;
  const std::string header = req.get_header_value("Cookie");
  std::size_t start = 0;
  while (start < header.size()) {
    std::size_t end = header.find(';', start);
    if (end == std::string::npos) end = header.size();
    const std::string item = header.substr(start, end - start);
    const std::size_t eq = item.find('=');
    if (eq != std::string::npos) {
      std::string name = item.substr(0, eq);
      name.erase(0, name.find_first_not_of(' '));
      cookies[name] = item.substr(eq + 1);
    }
    start = end + 1;
  }
  return cookies;
}

std::optional<std::int64_t> ParseId(const std::string& text) {
  if (text.empty() || text.size() > 18) return std::nullopt;
  std::int64_t value = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + (c - '0');
  }
  return value;
}

bool AcceptsGzip(const httplib::Request& req) {
  return req.get_header_value("Accept-Encoding").find("gzip") != std::string::npos;
}

std::string ClientAddress(const httplib::Request& req, bool behind_proxy) {
  const bool from_this_host = req.remote_addr == "127.0.0.1" || req.remote_addr == "::1" ||
                              req.remote_addr == "::ffff:127.0.0.1";
  if (!behind_proxy || !from_this_host) return req.remote_addr;
  const std::string forwarded = req.get_header_value("X-Real-IP");
  // The address nginx writes; anything else (empty, a list, a huge value) keeps the peer's.
  const bool plausible =
      !forwarded.empty() && forwarded.size() <= 45 &&
      forwarded.find_first_not_of("0123456789abcdefABCDEF.:") == std::string::npos;
  return plausible ? forwarded : req.remote_addr;
}

}  // namespace rio10
