#include "metrics/base/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <functional>
#include <random>
#include <system_error>
#include <thread>

namespace rio10 {
namespace fs = std::filesystem;
namespace {

std::string OsError(int error) { return std::generic_category().message(error); }

std::string UniqueSuffix() {
  static std::atomic<unsigned long> counter{0};
  thread_local std::mt19937_64 random(std::random_device{}());
  const std::size_t thread = std::hash<std::thread::id>{}(std::this_thread::get_id());
  return ".tmp." + std::to_string(::getpid()) + "." + std::to_string(thread % 1'000'000) + "." +
         std::to_string(counter.fetch_add(1)) + "." + std::to_string(random() % 1'000'000'000);
}

Status WriteAll(int fd, std::string_view contents, const fs::path& path) {
  while (!contents.empty()) {
    const ssize_t n = ::write(fd, contents.data(), contents.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Error{path.string() + ": write failed (disk full?): " + OsError(errno)};
    contents.remove_prefix(static_cast<std::size_t>(n));
  }
  return OkStatus();
}

Status SyncFolder(const fs::path& folder) {
  const fs::path name = folder.empty() ? fs::path(".") : folder;
  const int fd = ::open(name.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Error{name.string() + ": cannot open the folder to sync: " + OsError(errno)};
  const bool synced = ::fsync(fd) == 0;
  const int error = errno;
  ::close(fd);
  if (!synced) return Error{name.string() + ": cannot sync the folder: " + OsError(error)};
  return OkStatus();
}

}  // namespace

Status ReadFileInto(const fs::path& path, std::string& bytes) {
  bytes.clear();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Error{path.string() + ": cannot open: " + OsError(errno)};
  const auto read_error = [&](int error) {
    ::close(fd);
    bytes.clear();
    return Error{path.string() + ": read error: " + OsError(error)};
  };
  struct stat info {};
  if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode)) {
    bytes.resize(static_cast<std::size_t>(info.st_size));  // one block for the known size
  }
  std::size_t used = 0;
  while (used < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + used, bytes.size() - used);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return read_error(errno);
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  bytes.resize(used);
  char chunk[1 << 16];
  while (true) {  // to the end, even when the file grew or its size is unknown
    const ssize_t n = ::read(fd, chunk, sizeof(chunk));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return read_error(errno);
    if (n == 0) break;
    bytes.append(chunk, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return OkStatus();
}

Expected<std::string> ReadFile(const fs::path& path) {
  std::string bytes;
  if (Status read = ReadFileInto(path, bytes); !read.ok()) return read.error();
  return bytes;
}

Expected<TempFile> CreateTempFile(const fs::path& folder, std::string_view stem) {
  for (int attempt = 0; attempt < 8; ++attempt) {
    TempFile temp;
    temp.path = folder / (std::string(stem) + UniqueSuffix());
    temp.fd = ::open(temp.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (temp.fd >= 0) return temp;
    if (errno != EEXIST) {
      return Error{temp.path.string() + ": cannot create a temporary file: " + OsError(errno)};
    }
  }
  return Error{(folder / stem).string() + ": no unused temporary file name"};
}

Status RenameIntoPlace(const fs::path& temp, const fs::path& path, bool durable) {
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    return Error{path.string() + ": cannot rename the temporary file into place: " + ec.message()};
  }
  return durable ? SyncFolder(path.parent_path()) : OkStatus();
}

Status WriteFileAtomically(const fs::path& path, std::string_view contents,
                           const WriteOptions& options) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) return Error{path.parent_path().string() + ": cannot create folder: " + ec.message()};
  const fs::path folder = options.temp_folder.empty() ? path.parent_path() : options.temp_folder;
  Expected<TempFile> temp = CreateTempFile(folder, path.filename().string());
  if (!temp) return temp.error();
  Status written = WriteAll(temp->fd, contents, path);
  if (written.ok() && options.durable && ::fsync(temp->fd) != 0) {
    written = Error{path.string() + ": cannot sync: " + OsError(errno)};
  }
  if (::close(temp->fd) != 0 && written.ok()) {
    written = Error{path.string() + ": write failed (disk full?): " + OsError(errno)};
  }
  if (!written.ok()) {
    fs::remove(temp->path, ec);
    return written;
  }
  return RenameIntoPlace(temp->path, path, options.durable);
}

}  // namespace rio10
