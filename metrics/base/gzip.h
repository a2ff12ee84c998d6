// gzip in memory (RFC 1952 through zlib): the one deflate and inflate loop of every layer.
// Inflation reads concatenated members and can stop at an output cap (zip bombs).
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

enum class GunzipFailure { kNone, kTooLarge, kTruncated, kCorrupt };

struct Gunzipped {
  std::string bytes;  // empty on failure
  GunzipFailure failure = GunzipFailure::kNone;
  std::string zlib_message;  // for kCorrupt: what zlib said
  bool ok() const { return failure == GunzipFailure::kNone; }
};

// Inflates every member; fails with kTooLarge as soon as the output exceeds `max_bytes`.
Gunzipped Gunzip(std::string_view gzip,
                 std::size_t max_bytes = std::numeric_limits<std::size_t>::max());

// Gunzip with the failure as "NAME: ..." (refused above max_bytes, or not a valid gzip file).
Expected<std::string> GunzipNamed(std::string_view gzip, std::string_view name,
                                  std::size_t max_bytes);

}  // namespace rio10
