#include "submissions/upload_store.h"

#include <ctime>
#include <system_error>

#include "metrics/base/file_io.h"
#include "metrics/base/gzip.h"
#include "metrics/base/problem_list.h"
#include "submissions/crypto.h"

namespace rio10 {
namespace {

bool IsHexDigest(std::string_view text) {
  if (text.size() != 64) return false;
  for (char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

// Fast deflate: a pose file shrinks to about 40% at level 1 and to 38% at the default level 6,
// in a seventh of the time (measured on a 16 MB file of 150,000 pose lines).
constexpr int kStoreGzipLevel = 1;

}  // namespace

Expected<UploadStore> UploadStore::Open(const std::filesystem::path& root,
                                        std::size_t max_text_bytes) {
  std::error_code ec;
  std::filesystem::create_directories(root / "objects", ec);
  if (!ec) std::filesystem::create_directories(root / "tmp", ec);
  if (ec) return Error{"cannot create the upload store " + root.string() + ": " + ec.message()};
  return UploadStore(root, max_text_bytes, false);
}

UploadStore UploadStore::InDatabase(std::size_t max_text_bytes) {
  return UploadStore({}, max_text_bytes, true);
}

std::filesystem::path UploadStore::PathOf(std::string_view sha256_hex) const {
  const std::string hex(sha256_hex);
  return root_ / "objects" / hex.substr(0, 2) / hex;
}

bool UploadStore::Contains(std::string_view sha256_hex) const {
  return IsHexDigest(sha256_hex) && std::filesystem::exists(PathOf(sha256_hex));
}

Expected<std::string> UploadStore::Put(std::string_view text, sql::Database* db) const {
  const std::string digest = Sha256Hex(text);
  if (in_database_) {
    if (db == nullptr) return Error{"the upload store is in the database: no connection given"};
    const std::string compressed = Gzip(text, kStoreGzipLevel);
    if (compressed.empty()) return Error{"cannot compress the upload (zlib failed)"};
    sql::Query insert(db->Prepare(
        "INSERT INTO uploads (content_sha256, gzip_bytes, created_at) VALUES (?1, ?2, ?3) "
        "ON CONFLICT DO NOTHING"));
    insert.Bind(1, digest).BindBlob(2, compressed).Bind(3, std::int64_t{std::time(nullptr)});
    if (Status stored = insert.Run(); !stored.ok()) return stored.error();
    return digest;
  }
  const std::filesystem::path target = PathOf(digest);
  if (std::filesystem::exists(target)) return digest;
  const std::string compressed = Gzip(text, kStoreGzipLevel);
  if (compressed.empty()) return Error{"cannot compress the upload (zlib failed)"};
  // Durable: the rename publishes complete bytes even after a power loss.
  const Status written =
      WriteFileAtomically(target, compressed, {.durable = true, .temp_folder = root_ / "tmp"});
  if (!written.ok()) return written.error();
  return digest;
}

Expected<std::string> UploadStore::Get(std::string_view sha256_hex, sql::Database* db) const {
  if (!IsHexDigest(sha256_hex)) {
    return Error{Quoted(sha256_hex, '\'') + " is not a SHA-256 hex digest"};
  }
  if (in_database_) {
    if (db == nullptr) return Error{"the upload store is in the database: no connection given"};
    sql::Query select(db->Prepare("SELECT gzip_bytes FROM uploads WHERE content_sha256 = ?1"));
    select.Bind(1, sha256_hex);
    Expected<bool> row = select.Step();
    if (!row.ok()) return row.error();
    const std::string where = "stored upload " + std::string(sha256_hex) + " (database)";
    if (!*row) return Error{where + " is missing"};
    return Decode(select.GetString(0), sha256_hex, where);
  }
  const std::filesystem::path path = PathOf(sha256_hex);
  Expected<std::string> read = ReadFile(path);
  if (!read) return Error{"stored upload " + path.string() + " is missing"};
  return Decode(std::move(*read), sha256_hex, "stored upload " + path.string());
}

Expected<std::string> UploadStore::Decode(std::string text, std::string_view sha256_hex,
                                          const std::string& where) const {
  if (IsGzip(text)) {
    if (Sha256Hex(text) == sha256_hex) {
      // Stored plain by an older version, and itself gzip: never decoded twice.
      return Error{where +
                   " holds a gzip file inside a gzip upload (accepted before one gzip layer "
                   "was the rule); it is not scored"};
    }
    Gunzipped inflated = Gunzip(text, max_text_bytes_);
    if (!inflated.ok()) {
      return Error{where + ": " + GunzipFailureMessage(inflated, max_text_bytes_)};
    }
    text = std::move(inflated.bytes);
  }
  if (Sha256Hex(text) != sha256_hex) return Error{where + " is corrupt (digest mismatch)"};
  return text;
}

DecodedUpload DecodeUpload(std::string_view bytes, std::size_t max_decompressed_bytes) {
  DecodedUpload out;
  if (!IsGzip(bytes)) {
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
  Gunzipped inflated = Gunzip(bytes, max_decompressed_bytes);
  switch (inflated.failure) {
    case GunzipFailure::kNone:
      out.text = std::move(inflated.bytes);
      break;
    case GunzipFailure::kTooLarge:
      out.failure = DecodeFailure::kTooLarge;
      out.message = "the gzip file expands to more than the " +
                    std::to_string(max_decompressed_bytes) + " bytes allowed";
      break;
    case GunzipFailure::kTruncated:
      out.failure = DecodeFailure::kCorrupt;
      out.message = "the gzip file is truncated";
      break;
    case GunzipFailure::kCorrupt:
      out.failure = DecodeFailure::kCorrupt;
      out.message = "the gzip data is corrupt: " + inflated.zlib_message;
      break;
    case GunzipFailure::kNested:
      out.failure = DecodeFailure::kNested;
      out.message = GunzipFailureMessage(inflated, max_decompressed_bytes);
      break;
  }
  return out;
}

}  // namespace rio10
