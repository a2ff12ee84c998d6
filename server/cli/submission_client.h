// The client side of `rio10 submit` (docs/API.md): upload a pose file to a leaderboard, print
// its validation report, wait for the score and print the table.
#pragma once

#include <filesystem>
#include <string>

#include "metrics/base/expected.h"

namespace rio10 {

struct SubmissionUpload {
  std::string server;  // leaderboard URL, e.g. http://127.0.0.1:8010
  std::string token;   // API token
  std::string split = "val";
  std::string convention = "camera-to-world";  // how the file's poses are to be read
  std::string method, description, paper_url, code_url;
  bool is_public = false;
  std::filesystem::path file;  // pose file, plain or .gz
};

// Whether `server` is a URL an HTTP client can connect to (scheme, host, optional port).
bool IsUsableServerUrl(const std::string& server);

// Uploads, prints the validation text and the accepted id; unless `no_wait`, polls once a
// second for up to `timeout_s` and prints the summary. Fails on a refused upload, a failed
// scoring or the timeout, with the message to print.
Status SubmitAndWait(const SubmissionUpload& upload, bool no_wait, int timeout_s);

}  // namespace rio10
