// The server's request handling: the input is the byte stream of one client connection (up to
// four pipelined requests), served by the real route table from memory (memory_server.h), so
// httplib's request-line, header, chunked, gzip and multipart parsers and every route's own
// parsing (body limits, upload fields, query parameters, cookies, Authorization, JSON bodies)
// see it. @ANN_TOKEN@, @BEN_TOKEN@, @SESSION@ and @CSRF@ in the input become the fixture's
// secrets. Besides crashes, an answer breaking the server's rule for bad input is a finding:
// a 5xx other than 503, or an error (4xx) without a JSON body. RIO10_FUZZ_SHOW=1 prints the
// start of every answer (to check what a seed reaches).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "tests/fuzz/fuzz_support.h"
#include "tests/fuzz/memory_server.h"

namespace {

constexpr int kMaxRequests = 4;

std::string_view HeadOf(std::string_view answer) {
  return answer.substr(0, answer.find("\r\n\r\n"));
}

bool HasJsonBody(std::string_view answer) {
  const std::string_view head = HeadOf(answer);
  // httplib applies a Range header to error answers too: several ranges make it multipart.
  return head.find("\r\nContent-Type: application/json") != std::string_view::npos ||
         head.find("\r\nContent-Type: multipart/byteranges") != std::string_view::npos;
}

[[noreturn]] void Finding(const char* what, const rio10::fuzz::Answer& answer) {
  std::fprintf(stderr, "server_request: %s:\n%.4000s\n", what, answer.bytes.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool show = std::getenv("RIO10_FUZZ_SHOW") != nullptr;  // writing seeds
  const std::string connection =
      rio10::fuzz::ExpandSecrets(rio10::fuzz::AsText(data, size), rio10::fuzz::FixtureSecrets());
  for (const rio10::fuzz::Answer& answer : rio10::fuzz::ServeConnection(connection, kMaxRequests)) {
    if (show) std::fprintf(stderr, "%s%.300s\n\n", answer.interim.c_str(), answer.bytes.c_str());
    if (answer.status >= 500 && answer.status != 503) Finding("a 5xx answer", answer);
    if (answer.status >= 400 && !HasJsonBody(answer.bytes))
      Finding("an error without JSON", answer);
  }
  return 0;
}
