// The leaderboard service answering requests from memory, for the server_request fuzz target:
// the real route table (server/routes.h AddRoutes) on an httplib::Server whose connection
// loop is replaced by a byte buffer, so each input goes through httplib's own request-line,
// header, chunked, gzip and multipart parsing and then the project's handlers. The state is
// the one `rio10 serve` builds, over the tiny dataset of tests/testing/test_world.h: two users
// (`ann` with a password and a web session, `ben`), three scored submissions (1: ann val
// public, 2: ann test, 3: ben val private) and no scoring workers, so uploads stay queued.
// Every connection starts from that state (the uploads stored before stay in the store).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rio10::fuzz {

// What the server wrote for one request: interim answers ("HTTP/1.1 100 Continue"), then the
// final answer and its status code.
struct Answer {
  std::string interim;
  std::string bytes;  // the final answer: status line, headers, body
  int status = 0;     // 0: no final answer (the connection ended before a request line)
};

// The secrets of the fixture: inputs name them by placeholder (see ExpandSecrets).
struct Secrets {
  std::string ann_token;
  std::string ben_token;
  std::string session_cookie;  // ann's rio10_session value
  std::string session_csrf;    // its CSRF token
};

// Serves up to `max_requests` requests read in order from `connection` (keep-alive and
// pipelining as in httplib's connection loop, which stops once httplib closes the connection),
// starting from the state after the set-up: the database is restored for every connection.
// The server is set up on first use (about a second: the dataset is written and the three
// submissions are scored); a failed set-up aborts: a broken machine or fixture, not a finding.
std::vector<Answer> ServeConnection(std::string_view connection, int max_requests);
const Secrets& FixtureSecrets();

// `text` with @ANN_TOKEN@, @BEN_TOKEN@, @SESSION@ and @CSRF@ replaced by the secrets. The
// secrets are longer than their placeholders: use them in headers, not in bodies whose
// Content-Length is given.
std::string ExpandSecrets(std::string_view text, const Secrets& secrets);

}  // namespace rio10::fuzz
