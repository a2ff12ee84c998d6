// gzip in memory (RFC 1952 through zlib): the one deflate and inflate loop of every layer.
// Inflation reads concatenated members, can stop at an output cap (zip bombs) and decodes
// exactly one layer: an output that is gzip again is refused, never inflated a second time, so
// the cap on the output bounds all the work (the rule of every reader: verbs, uploads, store).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <string_view>

#include "metrics/base/expected.h"

namespace rio10 {

// True when `bytes` start with the gzip magic 1f 8b.
bool IsGzip(std::string_view bytes);

// One gzip member at zlib `level` (0..9); empty when zlib fails.
std::string Gzip(std::string_view bytes, int level = 6);

enum class GunzipFailure {
  kNone,
  kTooLarge,   // the output exceeds the cap
  kTruncated,  // the input ends inside a member
  kCorrupt,    // not deflate data, a bad checksum or length, junk after a member
  kNested,     // the output starts with the gzip magic: a gzip file inside a gzip file
};

struct Gunzipped {
  std::string bytes;  // empty on failure
  GunzipFailure failure = GunzipFailure::kNone;
  std::string zlib_message;  // for kCorrupt: what zlib said
  bool ok() const { return failure == GunzipFailure::kNone; }
};

// Inflates every member; fails with kTooLarge as soon as the output exceeds `max_bytes`, and
// with kNested as soon as its first two bytes are the gzip magic.
Gunzipped Gunzip(std::string_view gzip,
                 std::size_t max_bytes = std::numeric_limits<std::size_t>::max());

// What went wrong, for messages: "decompresses to more than MAX bytes; refused", "a gzip file
// inside a gzip file; ...", "not a valid gzip file (...)"; empty when ok.
std::string GunzipFailureMessage(const Gunzipped& result, std::size_t max_bytes);

// Gunzip with the failure as "NAME: " + GunzipFailureMessage.
Expected<std::string> GunzipNamed(std::string_view gzip, std::string_view name,
                                  std::size_t max_bytes);

}  // namespace rio10
