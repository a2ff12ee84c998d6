#include "submissions/upload_store.h"

#include <fcntl.h>
#include <sodium.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace rio10 {
namespace {

void EnsureSodium() {
  static const bool ready = [] {
    if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialise");
    return true;
  }();
  (void)ready;
}

bool IsHexDigest(std::string_view text) {
  if (text.size() != 64) return false;
  for (char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

std::string RandomHex(std::size_t bytes) {
  EnsureSodium();
  std::string raw(bytes, '\0');
  randombytes_buf(raw.data(), raw.size());
  std::string hex(bytes * 2 + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), reinterpret_cast<const unsigned char*>(raw.data()),
                 raw.size());
  hex.pop_back();
  return hex;
}

// Writes and fsyncs, so the rename publishes complete bytes even after a power loss.
Status WriteAndSync(const std::filesystem::path& path, std::string_view contents) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Error{"cannot create " + path.string()};
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      ::close(fd);
      return Error{"cannot write " + path.string() + " (disk full?)"};
    }
    written += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced) return Error{"cannot sync " + path.string()};
  return OkStatus();
}

}  // namespace

std::string Sha256Hex(std::string_view bytes) {
  EnsureSodium();
  std::array<unsigned char, crypto_hash_sha256_BYTES> digest{};
  crypto_hash_sha256(digest.data(), reinterpret_cast<const unsigned char*>(bytes.data()),
                     bytes.size());
  std::string hex(digest.size() * 2 + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), digest.data(), digest.size());
  hex.pop_back();
  return hex;
}

Expected<UploadStore> UploadStore::Open(const std::filesystem::path& root) {
  std::error_code ec;
  std::filesystem::create_directories(root / "objects", ec);
  if (!ec) std::filesystem::create_directories(root / "tmp", ec);
  if (ec) return Error{"cannot create the upload store " + root.string() + ": " + ec.message()};
  return UploadStore(root);
}

std::filesystem::path UploadStore::PathOf(std::string_view sha256_hex) const {
  const std::string hex(sha256_hex);
  return root_ / "objects" / hex.substr(0, 2) / hex;
}

bool UploadStore::Contains(std::string_view sha256_hex) const {
  return IsHexDigest(sha256_hex) && std::filesystem::exists(PathOf(sha256_hex));
}

Expected<std::string> UploadStore::Put(std::string_view contents) const {
  const std::string digest = Sha256Hex(contents);
  const std::filesystem::path target = PathOf(digest);
  if (std::filesystem::exists(target)) return digest;
  std::error_code ec;
  std::filesystem::create_directories(target.parent_path(), ec);
  if (ec) return Error{"cannot create " + target.parent_path().string() + ": " + ec.message()};
  const std::filesystem::path temp = root_ / "tmp" / (digest + "." + RandomHex(8));
  Status written = WriteAndSync(temp, contents);
  if (!written.ok()) {
    std::filesystem::remove(temp, ec);
    return written.error();
  }
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    return Error{"cannot move an upload into " + target.string() + ": " + ec.message()};
  }
  return digest;
}

Expected<std::string> UploadStore::Get(std::string_view sha256_hex) const {
  if (!IsHexDigest(sha256_hex)) {
    std::string message = "'";  // built by append: GCC 12 -Wrestrict misfires on "x" + string
    message.append(sha256_hex).append("' is not a SHA-256 hex digest");
    return Error{std::move(message)};
  }
  const std::filesystem::path path = PathOf(sha256_hex);
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"stored upload " + path.string() + " is missing"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string contents = std::move(buffer).str();
  if (Sha256Hex(contents) != sha256_hex) {
    return Error{"stored upload " + path.string() + " is corrupt (digest mismatch)"};
  }
  return contents;
}

DecodedUpload DecodeUpload(std::string_view bytes, std::size_t max_decompressed_bytes) {
  DecodedUpload out;
  const bool gzip = bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
                    static_cast<unsigned char>(bytes[1]) == 0x8b;
  if (!gzip) {
    if (bytes.size() > max_decompressed_bytes) {
      out.failure = DecodeFailure::kTooLarge;
      out.message = "the file has " + std::to_string(bytes.size()) + " bytes, more than the " +
                    std::to_string(max_decompressed_bytes) + " allowed";
      return out;
    }
    out.text.assign(bytes);
    return out;
  }
  out.was_gzip = true;
  z_stream stream{};
  if (inflateInit2(&stream, 16 + MAX_WBITS) != Z_OK) {
    out.failure = DecodeFailure::kCorrupt;
    out.message = "cannot initialise gzip decoding";
    return out;
  }
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  std::array<char, 1 << 16> chunk{};
  int rc = Z_OK;
  while (true) {
    stream.next_out = reinterpret_cast<Bytef*>(chunk.data());
    stream.avail_out = static_cast<uInt>(chunk.size());
    rc = inflate(&stream, Z_NO_FLUSH);
    const std::size_t produced = chunk.size() - stream.avail_out;
    if (out.text.size() + produced > max_decompressed_bytes) {
      out.failure = DecodeFailure::kTooLarge;
      out.message = "the gzip file expands to more than the " +
                    std::to_string(max_decompressed_bytes) + " bytes allowed";
      out.text.clear();
      break;
    }
    out.text.append(chunk.data(), produced);
    if (rc == Z_STREAM_END) {
      if (stream.avail_in == 0) break;
      inflateReset(&stream);  // concatenated gzip members
      continue;
    }
    if (rc != Z_OK && !(rc == Z_BUF_ERROR && stream.avail_in > 0)) {
      out.failure = DecodeFailure::kCorrupt;
      out.message = stream.avail_in == 0 ? "the gzip file is truncated"
                                         : std::string("the gzip data is corrupt: ") +
                                               (stream.msg ? stream.msg : "inflate failed");
      out.text.clear();
      break;
    }
  }
  inflateEnd(&stream);
  return out;
}

}  // namespace rio10
