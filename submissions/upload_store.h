// Uploaded submission files on disk, addressed by the SHA-256 of their decoded text:
// STORE/objects/ab/abcdef...  (64 hex digits), holding the text gzip-compressed (one member).
// Objects written before uploads were stored compressed hold the plain text under the same
// name; Get reads both (the text of a pose file never starts with the gzip magic). Written to
// STORE/tmp first and renamed into place, so a crash never leaves a half-written object;
// storing the same text twice is a no-op. Also the gzip decoding of uploads with a cap on the
// decompressed size. With PostgreSQL the same gzip objects live in the database's uploads table
// instead (UploadStore::InDatabase), so workers on other hosts read them.
//
// An upload is stored in three steps so that a refused or failed one leaves nothing behind:
// Stage (outside any transaction: compress; a folder store writes the object file), Attach
// (inside the transaction that inserts the submission: a database store inserts the uploads row,
// which commits or rolls back with the submission; a folder store checks the file is still
// there) and, when the submission was not inserted, Discard (a folder store removes the file
// this upload wrote unless a submission references it). Files of folder stores are removed only
// under the database's write lock after checking no submission references them, and Attach
// checks for them under the same lock, so a removal never races with an insert. What a crash
// between Stage and Discard leaves, RemoveOrphans removes (`rio10 serve` at its start).
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"
#include "submissions/sql_db.h"

namespace rio10 {

// The default cap on the decoded text of an upload (`rio10 serve --max-text-mb`).
inline constexpr std::size_t kDefaultMaxUploadTextBytes = std::size_t{256} << 20;

// An upload between Stage and Attach or Discard.
struct StagedUpload {
  std::string sha256_hex;   // of the decoded text
  std::string gzip_bytes;   // database stores: the row Attach inserts
  bool wrote_file = false;  // folder stores: this upload created the object file
};

// Orphans younger than this are left to the upload that is storing them.
inline constexpr std::chrono::seconds kOrphanMinAge{15 * 60};

class UploadStore {
 public:
  // Creates ROOT/objects and ROOT/tmp when missing. Get inflates at most `max_text_bytes`.
  static Expected<UploadStore> Open(const std::filesystem::path& root,
                                    std::size_t max_text_bytes = kDefaultMaxUploadTextBytes);
  // Objects in the uploads table of the database passed to Put and Get (PostgreSQL).
  static UploadStore InDatabase(std::size_t max_text_bytes = kDefaultMaxUploadTextBytes);

  // Stores the text compressed at once and returns the digest of the text (Stage and, for a
  // database store, Attach: tests and tools; uploads use the steps below). `db` is the
  // connection of a database store (ignored by a folder store).
  Expected<std::string> Put(std::string_view text, sql::Database* db = nullptr) const;
  // Step 1, outside any transaction: the digest and the compressed text; a folder store writes
  // the object file (durably, unless it exists).
  Expected<StagedUpload> Stage(std::string_view text) const;
  // Step 2, inside the transaction inserting the submission (SQLite: holding the write lock).
  // A database store inserts the uploads row (an existing one is locked and its created_at
  // renewed, so RemoveOrphans leaves it alone); a folder store answers false when the object
  // file is gone (a refused upload of the same text removed it meanwhile: Stage again).
  Expected<bool> Attach(const StagedUpload& staged, sql::Database& db) const;
  // Step 3, when the submission was refused or not inserted: a folder store removes the file
  // this upload wrote unless a submission references it (under the write lock). A database
  // store has nothing to do: the rolled back transaction took the row with it.
  Status Discard(const StagedUpload& staged, sql::Database& db) const;
  // Removes objects older than `min_age` that no submission references: what a crash or a lost
  // database between Stage and Discard left (folder stores, with their old temporary files),
  // or uploads rows stored before the row joined the submission's transaction (database
  // stores). Returns how many files or rows were removed.
  Expected<int> RemoveOrphans(sql::Database& db,
                              std::chrono::seconds min_age = kOrphanMinAge) const;
  // The text of a stored object, inflated (one gzip layer, at most max_text_bytes) or as stored
  // by older versions; fails when it is missing, does not decode, or its digest does not match.
  Expected<std::string> Get(std::string_view sha256_hex, sql::Database* db = nullptr) const;
  bool Contains(std::string_view sha256_hex) const;  // folder stores
  std::filesystem::path PathOf(std::string_view sha256_hex) const;
  const std::filesystem::path& root() const { return root_; }
  bool in_database() const { return in_database_; }

 private:
  UploadStore(std::filesystem::path root, std::size_t max_text_bytes, bool in_database)
      : root_(std::move(root)), max_text_bytes_(max_text_bytes), in_database_(in_database) {}
  Expected<std::string> Decode(std::string stored, std::string_view sha256_hex,
                               const std::string& where) const;
  // Removes the object file of `sha256_hex` unless a submission references it, in a write
  // transaction; true when removed.
  Expected<bool> RemoveIfUnreferenced(std::string_view sha256_hex, sql::Database& db) const;
  std::filesystem::path root_;
  std::size_t max_text_bytes_;
  bool in_database_ = false;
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
