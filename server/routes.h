// The route groups of the leaderboard server (docs/API.md, "Routes"); each adds its handlers
// to the httplib server. AddRoutes adds them all plus the shared handlers (body limits,
// errors, exceptions, the request counter).
#pragma once

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace rio10 {

struct ServerState;

void AddUploadRoute(httplib::Server& http, ServerState& state);       // upload_route.cc
void AddSubmissionRoutes(httplib::Server& http, ServerState& state);  // submission_routes.cc
void AddBoardRoutes(httplib::Server& http, ServerState& state);    // board_routes.cc: board, health
void AddSessionRoutes(httplib::Server& http, ServerState& state);  // session_routes.cc
void AddPageRoutes(httplib::Server& http, ServerState& state);     // page_routes.cc
void AddRoutes(httplib::Server& http, ServerState& state);         // route_table.cc

// page_routes.cc: the HTML 404 page for a browser (Accept: text/html) outside /api/, when the
// server has pages; false (nothing set) otherwise, and the JSON 404 applies.
bool SendNotFoundPage(const ServerState& state, const httplib::Request& req,
                      httplib::Response& res);

// A handler `void F(ServerState&, const Request&, Response&)` as an httplib handler.
template <typename Handler>
auto WithState(ServerState& state, Handler handler) {
  return [&state, handler](const auto& req, auto& res) { handler(state, req, res); };
}

}  // namespace rio10
