// Whole files in and out. Nothing half-written: every output file is written to a temporary
// sibling and renamed into place, so a crash or a full disk leaves either the old file or the
// new one; concurrent writers of one path (threads or processes) each publish a whole version.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"

namespace rio10 {

// The bytes of a file; the error names the path and the OS error.
Expected<std::string> ReadFile(const std::filesystem::path& path);
// The same into `bytes`, reusing its capacity (for readers of many files per thread).
Status ReadFileInto(const std::filesystem::path& path, std::string& bytes);

struct WriteOptions {
  bool durable = false;  // fsync the file and its folder: the bytes survive a power loss
  std::filesystem::path temp_folder;  // where the temporary lives (same file system); empty =
                                      // beside the target
};

// Writes `contents` to `path` atomically, creating parent folders.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents,
                           const WriteOptions& options = {});

// A new file in `folder` named after `stem` that no other thread or process uses (pid, thread,
// counter and random bits, created with O_EXCL), open for writing as `fd`.
struct TempFile {
  std::filesystem::path path;
  int fd = -1;
};
Expected<TempFile> CreateTempFile(const std::filesystem::path& folder, std::string_view stem);

// Renames `temp` onto `path` (removing `temp` on failure); with `durable`, also fsyncs the
// folder of `path` so the rename itself survives a power loss.
Status RenameIntoPlace(const std::filesystem::path& temp, const std::filesystem::path& path,
                       bool durable);

}  // namespace rio10
