#include "submissions/upload_store.h"

#include <ctime>
#include <optional>
#include <set>
#include <system_error>
#include <vector>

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

Expected<StagedUpload> UploadStore::Stage(std::string_view text) const {
  StagedUpload staged;
  staged.sha256_hex = Sha256Hex(text);
  const std::filesystem::path target =
      in_database_ ? std::filesystem::path() : PathOf(staged.sha256_hex);
  if (!in_database_ && std::filesystem::exists(target)) return staged;
  std::string compressed = Gzip(text, kStoreGzipLevel);
  if (compressed.empty()) return Error{"cannot compress the upload (zlib failed)"};
  if (in_database_) {
    staged.gzip_bytes = std::move(compressed);
    return staged;
  }
  // Durable: the rename publishes complete bytes even after a power loss.
  const Status written =
      WriteFileAtomically(target, compressed, {.durable = true, .temp_folder = root_ / "tmp"});
  if (!written.ok()) return written.error();
  staged.wrote_file = true;
  return staged;
}

Expected<bool> UploadStore::Attach(const StagedUpload& staged, sql::Database& db) const {
  if (!in_database_) return Contains(staged.sha256_hex);
  sql::Query insert(
      db.Prepare("INSERT INTO uploads (content_sha256, gzip_bytes, created_at) VALUES (?1, ?2, ?3) "
                 "ON CONFLICT (content_sha256) DO UPDATE SET created_at = EXCLUDED.created_at"));
  insert.Bind(1, staged.sha256_hex)
      .BindBlob(2, staged.gzip_bytes)
      .Bind(3, std::int64_t{std::time(nullptr)});
  if (Status stored = insert.Run(); !stored.ok()) return stored.error();
  return true;
}

Status UploadStore::Discard(const StagedUpload& staged, sql::Database& db) const {
  if (in_database_ || !staged.wrote_file) return OkStatus();
  Expected<bool> removed = RemoveIfUnreferenced(staged.sha256_hex, db);
  if (!removed.ok()) return removed.error();
  return OkStatus();
}

Expected<bool> UploadStore::RemoveIfUnreferenced(std::string_view sha256_hex,
                                                 sql::Database& db) const {
  // The write lock orders this with Attach's check in the inserting transactions.
  Expected<sql::Transaction> transaction =
      sql::Transaction::Begin(db, sql::Transaction::Mode::kImmediate);
  if (!transaction.ok()) return transaction.error();
  sql::Query used(db.Prepare("SELECT COUNT(*) FROM submissions WHERE content_sha256 = ?1"));
  used.Bind(1, sha256_hex);
  Expected<bool> row = used.Step();
  if (!row.ok()) return row.error();
  if (used.GetInt64(0) > 0) return false;
  std::error_code ec;
  const bool removed = std::filesystem::remove(PathOf(sha256_hex), ec);
  if (ec) return Error{"cannot remove " + PathOf(sha256_hex).string() + ": " + ec.message()};
  return removed;
}

Expected<int> UploadStore::RemoveOrphans(sql::Database& db, std::chrono::seconds min_age) const {
  if (in_database_) {
    // A row an inserting transaction uses is locked and fresh (Attach's DO UPDATE): the DELETE
    // waits for it and then skips it.
    sql::Query remove(db.Prepare(
        "DELETE FROM uploads WHERE created_at < ?1 AND NOT EXISTS (SELECT 1 FROM submissions "
        "WHERE submissions.content_sha256 = uploads.content_sha256)"));
    remove.Bind(1, std::int64_t{std::time(nullptr)} - min_age.count());
    if (Status run = remove.Run(); !run.ok()) return run.error();
    return static_cast<int>(remove.Changes());
  }
  const auto cutoff = std::filesystem::file_time_type::clock::now() - min_age;
  // The old files of a folder (its subfolders too); nullopt when it cannot be listed.
  auto old_files = [&](const std::filesystem::path& folder)
      -> std::optional<std::vector<std::filesystem::path>> {
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    std::filesystem::recursive_directory_iterator it(folder, ec), end;
    for (; !ec && it != end; it.increment(ec)) {
      std::error_code stat;
      const bool file = it->is_regular_file(stat);
      const auto written = it->last_write_time(stat);
      if (!stat && file && written < cutoff) files.push_back(it->path());
    }
    if (ec) return std::nullopt;
    return files;
  };
  const std::optional<std::vector<std::filesystem::path>> temporaries = old_files(root_ / "tmp");
  const std::optional<std::vector<std::filesystem::path>> objects = old_files(root_ / "objects");
  if (!temporaries || !objects) return Error{"cannot list the upload store " + root_.string()};
  int removed = 0;
  for (const std::filesystem::path& temporary : *temporaries) {
    std::error_code ec;
    removed += std::filesystem::remove(temporary, ec) ? 1 : 0;
  }
  // The candidates without any lock; each is checked again under the write lock before removal.
  std::set<std::string> referenced;
  {
    sql::Query used(db.Prepare("SELECT DISTINCT content_sha256 FROM submissions"));
    while (true) {
      Expected<bool> row = used.Step();
      if (!row.ok()) return row.error();
      if (!*row) break;
      referenced.insert(used.GetString(0));
    }
  }
  for (const std::filesystem::path& object : *objects) {
    const std::string digest = object.filename().string();
    if (!IsHexDigest(digest) || referenced.count(digest) > 0) continue;
    Expected<bool> gone = RemoveIfUnreferenced(digest, db);
    if (!gone.ok()) return gone.error();
    removed += *gone ? 1 : 0;
  }
  return removed;
}

Expected<std::string> UploadStore::Put(std::string_view text, sql::Database* db) const {
  if (in_database_ && db == nullptr) {
    return Error{"the upload store is in the database: no connection given"};
  }
  Expected<StagedUpload> staged = Stage(text);
  if (!staged.ok()) return staged.error();
  if (in_database_) {
    if (Expected<bool> attached = Attach(*staged, *db); !attached.ok()) return attached.error();
  }
  return staged->sha256_hex;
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
