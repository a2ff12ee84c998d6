// Replay driver of the normal build: runs LLVMFuzzerTestOneInput once on every file of the
// folders given on the command line (sorted, not recursive) and prints how many. Exits 2 when a
// folder is missing or holds no file. A finding (crash, abort, uncaught exception) ends the
// process abnormally after naming the input on stderr.
#include <unistd.h>
#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

char g_current[4096] = "";  // the input being replayed, for the crash message
volatile std::sig_atomic_t g_said = 0;

void SayCurrent() {
  if (g_said) return;
  g_said = 1;
  const char prefix[] = "replay: finding while running ";
  if (::write(STDERR_FILENO, prefix, sizeof prefix - 1) < 0) return;
  if (::write(STDERR_FILENO, g_current, std::strlen(g_current)) < 0) return;
  if (::write(STDERR_FILENO, "\n", 1) < 0) return;
}

void OnSignal(int signal) {
  SayCurrent();
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

void OnTerminate() {
  SayCurrent();
  if (const std::exception_ptr current = std::current_exception()) {
    try {
      std::rethrow_exception(current);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "replay: uncaught exception: %s\n", e.what());
    } catch (...) {
      std::fprintf(stderr, "replay: uncaught exception of unknown type\n");
    }
  }
  std::abort();
}

bool ReadAll(const std::filesystem::path& path, std::vector<std::uint8_t>* bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FOLDER...\n", argv[0]);
    return 2;
  }
  std::set_terminate(OnTerminate);
  for (const int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(signal, OnSignal);
  std::size_t total = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path folder = argv[i];
    std::error_code error;
    if (!std::filesystem::is_directory(folder, error)) {
      std::fprintf(stderr, "replay: %s: not a folder\n", folder.c_str());
      return 2;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
    if (error || files.empty()) {
      std::fprintf(stderr, "replay: %s: %s\n", folder.c_str(),
                   error ? error.message().c_str() : "no input file");
      return 2;
    }
    std::sort(files.begin(), files.end());
    std::vector<std::uint8_t> bytes;
    for (const auto& file : files) {
      if (!ReadAll(file, &bytes)) {
        std::fprintf(stderr, "replay: %s: cannot read\n", file.c_str());
        return 2;
      }
      std::snprintf(g_current, sizeof g_current, "%s", file.c_str());
      LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    }
    g_current[0] = '\0';
    std::printf("replay: %zu inputs from %s\n", files.size(), folder.c_str());
    total += files.size();
  }
  std::printf("replay: %zu inputs, no finding\n", total);
  return 0;
}
