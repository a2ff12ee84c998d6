// Reading the parts of a request the routes share: cookies, numeric ids, Accept-Encoding.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace httplib {
struct Request;
}

namespace rio10 {

std::map<std::string, std::string> ParseCookies(const httplib::Request& req);
// A decimal id of at most 18 digits (no sign, no spaces).
std::optional<std::int64_t> ParseId(const std::string& text);
bool AcceptsGzip(const httplib::Request& req);
// The client's address: the connection's, or with `behind_proxy` the X-Real-IP that a proxy on
// this host (a loopback peer) sets; a client that reaches the server directly cannot choose it.
std::string ClientAddress(const httplib::Request& req, bool behind_proxy);

}  // namespace rio10
