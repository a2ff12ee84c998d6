#include "metrics/base/file_io.h"

#include <cstdio>
#include <fstream>
#include <system_error>
#include <unistd.h>

namespace rio10 {
namespace fs = std::filesystem;

Status WriteFileAtomically(const fs::path& path, std::string_view contents) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) return Error{path.parent_path().string() + ": cannot create folder: " + ec.message()};
  const fs::path temp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) return Error{temp.string() + ": cannot open for writing"};
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(temp, ec);
      return Error{temp.string() + ": write failed (disk full?)"};
    }
  }
  fs::rename(temp, path, ec);
  if (ec) {
    fs::remove(temp, ec);
    return Error{path.string() + ": cannot rename the temporary file into place"};
  }
  return OkStatus();
}

}  // namespace rio10
