// Tests only (header-only, not part of rio10_server): runs the real `rio10` binary as child
// processes (`rio10 serve`, `rio10 worker`, `rio10 admin`, `rio10 submit`) so tests can
// kill -9 them, stop and continue them, and read what they printed.
#pragma once

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/testing/temp_dir.h"

namespace rio10::testing {

// <build>/rio10: from RIO10_BINARY_DIR (set by CTest), else next to this test's folder.
inline std::filesystem::path Rio10Binary() {
  if (std::getenv("RIO10_BINARY_DIR") != nullptr) return BinaryDir() / "rio10";
  std::error_code ec;
  return std::filesystem::read_symlink("/proc/self/exe", ec).parent_path().parent_path() / "rio10";
}

inline std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// A child process running `rio10 ARGS...` with stdout and stderr in files.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& args, const std::filesystem::path& log_prefix)
      : stdout_path_(log_prefix.string() + ".out"), stderr_path_(log_prefix.string() + ".err") {
    const std::string binary = Rio10Binary().string();
    std::vector<std::string> argv_strings = {binary};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    pid_ = fork();
    if (pid_ == 0) {
      std::FILE* out = std::freopen(stdout_path_.c_str(), "w", stdout);
      std::FILE* err = std::freopen(stderr_path_.c_str(), "w", stderr);
      if (out == nullptr || err == nullptr) _exit(127);
      std::vector<char*> argv;
      for (std::string& s : argv_strings) argv.push_back(s.data());
      argv.push_back(nullptr);
      execv(binary.c_str(), argv.data());
      _exit(127);
    }
  }
  ~ChildProcess() { Kill(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0 && !reaped_; }
  std::string Stdout() const { return ReadWholeFile(stdout_path_); }
  std::string Stderr() const { return ReadWholeFile(stderr_path_); }

  // kill -9 and reap; the exit status as waitpid reports it.
  int Kill() { return SignalAndWait(SIGKILL); }
  int Terminate() { return SignalAndWait(SIGTERM); }
  void Stop() const { kill(pid_, SIGSTOP); }
  void Continue() const { kill(pid_, SIGCONT); }

  // Waits until stdout matches `pattern` (its first group is returned) or the process ends.
  std::string WaitForOutput(const std::string& pattern, std::chrono::milliseconds timeout) {
    const std::regex re(pattern);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      std::smatch match;
      const std::string text = Stdout();
      if (std::regex_search(text, match, re)) return match.size() > 1 ? match[1].str() : match[0];
      int status = 0;
      if (!reaped_ && waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return "";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return "";
  }
  // The port of `rio10 serve`'s "listening on http://127.0.0.1:PORT/" line; empty when it ended
  // or did not print it within `timeout`.
  std::string WaitForListeningPort(std::chrono::milliseconds timeout) {
    return WaitForOutput(R"(listening on http://127\.0\.0\.1:(\d+)/)", timeout);
  }

 private:
  int SignalAndWait(int signal) {
    if (pid_ <= 0 || reaped_) return -1;
    kill(pid_, SIGCONT);  // a stopped process must run to handle SIGTERM
    kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    reaped_ = true;
    return status;
  }

  std::string stdout_path_;
  std::string stderr_path_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

inline std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout
  std::string errors;  // stderr
};

// Runs `rio10 ARGS` to completion; `dir` holds the captured output files.
inline CliRun RunRio10(const std::filesystem::path& dir, const std::vector<std::string>& args) {
  std::string command = ShellQuote(Rio10Binary().string());
  for (const std::string& arg : args) command.append(" ").append(ShellQuote(arg));
  const std::filesystem::path out = dir / "cli.out", err = dir / "cli.err";
  command.append(" >").append(ShellQuote(out.string()));
  command.append(" 2>").append(ShellQuote(err.string())).append(" </dev/null");
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.output = ReadWholeFile(out);
  run.errors = ReadWholeFile(err);
  return run;
}

}  // namespace rio10::testing
