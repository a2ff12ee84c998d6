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

// How `rio10 submit` waits and what it prints.
struct SubmitWaitOptions {
  bool no_wait = false;  // return once the upload is accepted
  int timeout_s = 3600;  // how long to poll for the score
  bool quiet = false;    // print nothing but errors (and --json)
  bool json = false;     // print the submission's final state as JSON instead of the table
};

// Whether `server` is a URL an HTTP client can connect to (scheme, host, optional port).
bool IsUsableServerUrl(const std::string& server);

// Uploads, prints the validation text and the accepted id; unless `no_wait`, polls once a
// second for up to `timeout_s` and prints the summary. Fails on a server that cannot be
// reached (saying how to check it), a refused upload, a failed scoring or the timeout, with
// the message to print.
Status SubmitAndWait(const SubmissionUpload& upload, const SubmitWaitOptions& wait);

}  // namespace rio10
