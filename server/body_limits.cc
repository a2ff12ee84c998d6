#include "server/body_limits.h"

#include <strings.h>

#include <string>

#include "server/http_answers.h"
#include "server/http_request.h"

#include "server/http.h"

namespace rio10 {
namespace {

bool Refuse(httplib::Response& res, int status, std::string_view code, std::string_view message) {
  SendError(res, status, code, message);
  res.set_header("Connection", "close");  // the unread body must not be parsed as a request
  return true;
}

}  // namespace

bool IsUploadRoute(const httplib::Request& req) {
  return req.method == "POST" && req.path == "/api/v1/submissions";
}

namespace {

// Methods whose body httplib 0.11 reads (its expect_content); any other method's body would be
// parsed as the next request.
bool HasBodyMethod(const httplib::Request& req) {
  return req.method == "POST" || req.method == "PUT" || req.method == "PATCH" ||
         req.method == "DELETE" || req.method == "PRI";
}

// The framing of the body when one reading of it is not certain: both framing headers (RFC
// 9112 6.3: a request smuggling vector), a repeated header, a coding httplib does not decode
// ("Chunked" it does, "gzip, chunked" it does not), a body where httplib reads none.
bool RefuseFraming(const httplib::Request& req, httplib::Response& res) {
  const std::size_t lengths = req.get_header_value_count("Content-Length");
  const std::size_t codings = req.get_header_value_count("Transfer-Encoding");
  if (lengths > 0 && codings > 0) {
    return Refuse(res, 400, "bad_framing",
                  "Content-Length and Transfer-Encoding together are ambiguous: send one");
  }
  if (lengths > 1) return Refuse(res, 400, "bad_framing", "Content-Length is sent more than once");
  if (codings > 1 || (codings == 1 && strcasecmp(req.get_header_value("Transfer-Encoding").c_str(),
                                                 "chunked") != 0)) {
    return Refuse(res, 501, "unsupported_transfer_encoding",
                  "the only Transfer-Encoding understood is `chunked` (once)");
  }
  if (HasBodyMethod(req)) return false;
  if (codings == 1 || (lengths == 1 && ParseId(req.get_header_value("Content-Length")) != 0)) {
    return Refuse(res, 400, "bad_framing", "a " + req.method + " request has no body");
  }
  return false;
}

}  // namespace

bool RefuseBody(const httplib::Request& req, httplib::Response& res, const BodyLimits& limits) {
  if (RefuseFraming(req, res)) return true;
  if (!HasBodyMethod(req)) return false;
  const bool upload = IsUploadRoute(req);
  const std::size_t cap = upload ? limits.upload_bytes : limits.small_bytes;
  if (req.has_header("Content-Length")) {
    const std::string length = req.get_header_value("Content-Length");
    const std::optional<std::int64_t> bytes = ParseId(length);
    if (!bytes) return Refuse(res, 400, "bad_content_length", "Content-Length is not a number");
    if (static_cast<std::uint64_t>(*bytes) <= cap) return false;
    return Refuse(res, 413, "payload_too_large",
                  "the request body has " + length + " bytes; the limit is " + std::to_string(cap) +
                      (upload ? " (gzip the file: it is accepted)" : ""));
  }
  if (req.has_header("Transfer-Encoding")) {  // chunked (RefuseFraming)
    if (upload) return false;                 // counted while reading (ReadUploadBody)
    return Refuse(res, 411, "length_required",
                  "send a Content-Length header (chunked bodies are accepted only for uploads)");
  }
  if (req.method == "DELETE") return false;  // httplib reads no body (RFC 9110: none expected)
  return Refuse(res, 411, "length_required", "send a Content-Length header (0 for an empty body)");
}

namespace {

// Counts the body bytes against the upload limit. Past the limit a little more is read and
// dropped, so a client still sending gets the 413 answer instead of a reset connection.
class BodyCounter {
 public:
  explicit BodyCounter(std::size_t limit_bytes) : limit_bytes_(limit_bytes) {}
  // False once the body is over the limit (the bytes are then dropped).
  bool Add(std::size_t n) {
    total_ += n;
    return total_ <= limit_bytes_;
  }
  bool over() const { return total_ > limit_bytes_; }
  bool KeepDraining() const { return total_ <= limit_bytes_ + kDrainBytes; }

 private:
  static constexpr std::size_t kDrainBytes = 1u << 20;
  std::size_t limit_bytes_;
  std::size_t total_ = 0;
};

// What went wrong with a form field, if anything.
struct FieldProblem {
  std::string duplicate;  // a form field (or the file) sent twice
  std::string oversized;  // a form field over the small-body limit
};

// Reads the multipart parts: the file into `file`, the other fields into upload.fields.
bool ReadMultipartBody(const httplib::ContentReader& reader, const BodyLimits& limits,
                       BodyCounter& counter, UploadRequest& upload, std::string& file,
                       bool& saw_file, FieldProblem& problem) {
  std::string current;
  return reader(
      [&](const httplib::MultipartFormData& part) {
        current = part.name;
        if (current == "file" ? saw_file : upload.fields.contains(current)) {
          problem.duplicate = current;  // they used to be concatenated
          return false;
        }
        if (current == "file") {
          saw_file = true;
          if (!part.filename.empty()) upload.file_name = part.filename;
        } else {
          upload.fields[current];
        }
        return true;
      },
      [&](const char* data, std::size_t n) {
        if (!counter.Add(n)) return counter.KeepDraining();
        if (current == "file") {
          file.append(data, n);
          return true;
        }
        std::string& field = upload.fields[current];
        if (field.size() + n > limits.small_bytes) {
          problem.oversized = current;
          return false;
        }
        field.append(data, n);
        return true;
      });
}

}  // namespace

std::optional<UploadRequest> ReadUploadBody(const httplib::Request& req, httplib::Response& res,
                                            const httplib::ContentReader& reader,
                                            const BodyLimits& limits) {
  UploadRequest upload;
  std::string file;
  bool saw_file = false;
  BodyCounter counter(limits.upload_bytes);
  FieldProblem field;
  bool ok = true;
  if (req.is_multipart_form_data()) {
    ok = ReadMultipartBody(reader, limits, counter, upload, file, saw_file, field);
    saw_file = saw_file && !file.empty();  // an empty file part is no file
  } else {
    saw_file = true;
    ok = reader([&](const char* data, std::size_t n) {
      if (!counter.Add(n)) return counter.KeepDraining();
      file.append(data, n);
      return true;
    });
    // The query holds the fields; never the CSRF token (it would end up in logs and history).
    for (const auto& [key, value] : req.params) {
      if (key != "csrf_token") upload.fields[key] = value;
    }
    if (req.has_param("file_name")) upload.file_name = req.get_param_value("file_name");
  }
  if (counter.over()) {
    Refuse(res, 413, "payload_too_large",
           "the upload exceeds " + std::to_string(limits.upload_bytes) +
               " bytes (gzip the file: it is accepted)");
    return std::nullopt;
  }
  if (!field.duplicate.empty()) {
    Refuse(res, 400, "bad_field", "`" + field.duplicate + "` is sent twice: send each field once");
    return std::nullopt;
  }
  if (!field.oversized.empty()) {
    Refuse(res, 413, "payload_too_large",
           "the form field `" + field.oversized + "` exceeds " +
               std::to_string(limits.small_bytes) + " bytes");
    return std::nullopt;
  }
  if (!ok) {
    Refuse(res, 400, "bad_body", "the request body could not be read (truncated?)");
    return std::nullopt;
  }
  if (saw_file) upload.file = std::move(file);
  return upload;
}

}  // namespace rio10
