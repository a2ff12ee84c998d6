// Body framing and limits (docs/API.md, "Limits"). cpp-httplib 0.11 enforces its payload limit
// only when a Content-Length is sent, so the server checks every body itself: before routing
// (one unambiguous framing; the declared length; non-upload routes refuse chunked or
// length-less bodies) and while reading an upload (counted bytes, whatever the framing). A
// refusal closes the connection so an unread body is never parsed as a request.
#pragma once

#include <cstddef>
#include <optional>

#include "submissions/upload_intake.h"

namespace httplib {
struct Request;
struct Response;
class ContentReader;
}  // namespace httplib

namespace rio10 {

struct BodyLimits {
  std::size_t upload_bytes = 64u << 20;  // POST /api/v1/submissions, compressed or not
  std::size_t small_bytes = 64u << 10;   // every other route; also each upload form field
};

bool IsUploadRoute(const httplib::Request& req);

// Before routing: true, with the answer (400, 411, 413 or 501) set, when the body's framing or
// declared size is refused.
bool RefuseBody(const httplib::Request& req, httplib::Response& res, const BodyLimits& limits);

// The upload's file and fields (multipart form, or raw body + query parameters), counting
// bytes against the cap. nullopt, with the answer (400 or 413) set, when too large or
// malformed. The user id is left for the caller to fill.
std::optional<UploadRequest> ReadUploadBody(const httplib::Request& req, httplib::Response& res,
                                            const httplib::ContentReader& reader,
                                            const BodyLimits& limits);

}  // namespace rio10
