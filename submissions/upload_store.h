// Uploaded submission files on disk, addressed by the SHA-256 of their (decompressed) bytes:
// STORE/objects/ab/abcdef...  (64 hex digits). Written to STORE/tmp first and renamed into
// place, so a crash never leaves a half-written object; storing the same bytes twice is a
// no-op. Also the gzip decoding of uploads with a cap on the decompressed size.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"

namespace rio10 {

class UploadStore {
 public:
  // Creates ROOT/objects and ROOT/tmp when missing.
  static Expected<UploadStore> Open(const std::filesystem::path& root);

  // Stores the bytes and returns their digest.
  Expected<std::string> Put(std::string_view contents) const;
  // The bytes of a stored object; fails when it is missing or its digest does not match.
  Expected<std::string> Get(std::string_view sha256_hex) const;
  bool Contains(std::string_view sha256_hex) const;
  std::filesystem::path PathOf(std::string_view sha256_hex) const;
  const std::filesystem::path& root() const { return root_; }

 private:
  explicit UploadStore(std::filesystem::path root) : root_(std::move(root)) {}
  std::filesystem::path root_;
};

enum class DecodeFailure {
  kNone,
  kTooLarge,  // the text exceeds max_decompressed_bytes
  kCorrupt,   // truncated or corrupt gzip
  kNested,    // a gzip file inside the gzip file (one layer is decoded, metrics/base/gzip.h)
};

struct DecodedUpload {
  std::string text;  // the file as text (decompressed when gzip)
  bool was_gzip = false;
  DecodeFailure failure = DecodeFailure::kNone;
  std::string message;  // for failures: what is wrong, with the limit
};

// Plain text is passed through; gzip (magic 1f 8b, several members allowed) is inflated, one
// layer only. Stops with kTooLarge as soon as the output would exceed max_decompressed_bytes
// (zip bombs), with kNested as soon as the output is gzip again. The text is never gzip.
DecodedUpload DecodeUpload(std::string_view bytes, std::size_t max_decompressed_bytes);

}  // namespace rio10
