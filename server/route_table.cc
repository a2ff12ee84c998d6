// Every route of the server, plus what applies to all of them: the body framing and limits
// and the Authorization header before routing, the security headers and the connection's end
// after, JSON error bodies for httplib's own errors, the exception handler (500) and the
// request counter of /metrics.
#include <cstdio>
#include <exception>
#include <string>

#include "server/body_limits.h"
#include "server/http_answers.h"
#include "server/http_server.h"
#include "server/request_auth.h"
#include "server/routes.h"
#include "server/server_state.h"

#include "server/http.h"

namespace rio10 {
namespace {

// Before any route: an Authorization header that names no valid token is a 401 wherever it is
// sent, never an anonymous request (docs/API.md, "Authentication"). The refusal closes the
// connection, since a body was not read.
bool RefuseBadAuthorization(ServerState& state, const httplib::Request& req,
                            httplib::Response& res) {
  if (!req.has_header("Authorization")) return false;
  std::optional<DbPool::Lease> db = state.Db(res);
  const bool refused = !db || RefuseInvalidAuthorization(req, res, **db);
  if (refused) res.set_header("Connection", "close");
  return refused;
}

httplib::Server::HandlerResponse AnswerHttpError(const ServerState& state,
                                                 const httplib::Request& req,
                                                 httplib::Response& res) {
  if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
  if (res.status == 404) {
    // A browser gets a page it can navigate from; API clients the JSON error.
    if (req.method == "GET" && SendNotFoundPage(state, req, res)) {
      return httplib::Server::HandlerResponse::Handled;
    }
    SendError(res, 404, "not_found", "no route " + req.method + " " + req.path);
    return httplib::Server::HandlerResponse::Handled;
  }
  if (res.status == 413) {
    SendError(res, 413, "payload_too_large", "the request body is too large");
  } else {
    SendError(res, res.status, "http_error", "HTTP " + std::to_string(res.status));
  }
  // httplib refused the request itself (malformed, too long): what follows is not trusted.
  res.set_header("Connection", "close");
  return httplib::Server::HandlerResponse::Handled;
}

std::string WhatOf(const std::exception_ptr& ep) {
  try {
    if (ep) std::rethrow_exception(ep);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
  }
  return "unknown";
}

void AddSharedHandlers(httplib::Server& http, ServerState& state) {
  http.set_pre_routing_handler([&state](const httplib::Request& req, httplib::Response& res) {
    const BodyLimits limits{state.options.max_upload_bytes, state.options.max_small_body_bytes};
    return RefuseBody(req, res, limits) || RefuseBadAuthorization(state, req, res)
               ? httplib::Server::HandlerResponse::Handled
               : httplib::Server::HandlerResponse::Unhandled;
  });
  http.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    HttpServer::EndConnectionIfClosing(res);
  });
  http.set_error_handler(httplib::Server::HandlerWithResponse(
      [&state](const httplib::Request& req, httplib::Response& res) {
        return AnswerHttpError(state, req, res);
      }));
  http.set_exception_handler([&state](const httplib::Request& req, httplib::Response& res,
                                      std::exception_ptr ep) {
    if (!state.options.quiet) {
      std::fprintf(stderr, "%s %s: %s\n", req.method.c_str(), req.path.c_str(), WhatOf(ep).c_str());
    }
    SendError(res, 500, "internal_error", "the server failed on this request");
  });
  http.set_logger([&state](const httplib::Request& req, const httplib::Response& res) {
    state.counters.CountRequest(req.method, res.status);
  });
}

}  // namespace

void AddRoutes(httplib::Server& http, ServerState& state) {
  AddSharedHandlers(http, state);
  AddUploadRoute(http, state);
  AddSubmissionRoutes(http, state);
  AddBoardRoutes(http, state);
  AddSessionRoutes(http, state);
  AddPageRoutes(http, state);
}

}  // namespace rio10
