// The HTTP server: httplib::Server plus what cpp-httplib 0.11 (a compiled Debian library) does
// not do.
//  - Listen backlog: 0.11 calls listen(sock, 5), so a burst of connections (50 parallel
//    uploads) overflowed the accept queue and was reset. RaiseListenBacklog listens again on
//    the bound socket with SOMAXCONN; on Linux a second listen() updates the backlog (the
//    kernel caps it at net.core.somaxconn).
//  - Closing: 0.11 sends the `Connection: close` a handler sets but keeps reading the
//    connection, so the unread body of a refused request (411, 413) was parsed as the next
//    request. Here each connection runs in this class's keep-alive loop (0.11's, around the same
//    process_request) and ends after an answer that says `Connection: close`; what the client
//    still sends is read and dropped for a moment (until a 100 ms pause, at most 1 s or
//    1 MiB), so it gets the answer rather than a reset.
//  - Owning the port: 0.11 sets SO_REUSEPORT on the listening socket, so a second server bound
//    to a port in use and the kernel spread connections between the two. Here the socket gets
//    SO_REUSEADDR only (a restart may bind at once beside old TIME_WAIT connections), and a
//    port another process listens on is refused (EADDRINUSE).
#pragma once

#include "server/http.h"

namespace rio10 {

class HttpServer : public httplib::Server {
 public:
  HttpServer();
  // After bind_to_port or bind_to_any_port; false when listen() fails.
  bool RaiseListenBacklog();
  // For the post-routing handler, which sees every answer: one with `Connection: close` ends
  // its connection after it is sent (httplib's `Keep-Alive` header is dropped from it).
  static void EndConnectionIfClosing(httplib::Response& res);

 private:
  bool process_and_close_socket(socket_t sock) override;
};

}  // namespace rio10
