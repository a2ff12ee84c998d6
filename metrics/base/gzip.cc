#include "metrics/base/gzip.h"

#include <zlib.h>

#include <algorithm>
#include <array>

namespace rio10 {
namespace {

// ISIZE, the size of the last member mod 2^32: a reserve hint only.
std::size_t LastMemberSize(std::string_view gzip) {
  if (gzip.size() < 4) return 0;
  const auto* tail = reinterpret_cast<const unsigned char*>(gzip.data() + gzip.size() - 4);
  return tail[0] | (tail[1] << 8) | (tail[2] << 16) | (static_cast<std::size_t>(tail[3]) << 24);
}

Gunzipped Failed(GunzipFailure failure, std::string zlib_message = {}) {
  Gunzipped out;
  out.failure = failure;
  out.zlib_message = std::move(zlib_message);
  return out;
}

}  // namespace

bool IsGzip(std::string_view bytes) { return bytes.starts_with("\x1f\x8b"); }

std::string Gzip(std::string_view bytes, int level) {
  z_stream stream{};
  if (deflateInit2(&stream, level, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return {};
  }
  std::string out(deflateBound(&stream, bytes.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  stream.avail_in = static_cast<uInt>(bytes.size());
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  const int result = deflate(&stream, Z_FINISH);
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return result == Z_STREAM_END ? out : std::string();
}

Gunzipped Gunzip(std::string_view gzip, std::size_t max_bytes) {
  z_stream stream{};
  if (inflateInit2(&stream, 16 + MAX_WBITS) != Z_OK) {
    return Failed(GunzipFailure::kCorrupt, "cannot initialise zlib");
  }
  std::string out;
  out.reserve(std::min(LastMemberSize(gzip), max_bytes));
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gzip.data()));
  stream.avail_in = static_cast<uInt>(gzip.size());
  std::array<char, 1 << 16> chunk;
  int status = Z_OK;
  bool magic_checked = false;
  while (true) {
    stream.next_out = reinterpret_cast<Bytef*>(chunk.data());
    stream.avail_out = static_cast<uInt>(chunk.size());
    status = inflate(&stream, Z_NO_FLUSH);
    if (status != Z_OK && status != Z_STREAM_END) break;
    const std::size_t produced = chunk.size() - stream.avail_out;
    if (produced > max_bytes - out.size()) {
      inflateEnd(&stream);
      return Failed(GunzipFailure::kTooLarge);
    }
    out.append(chunk.data(), produced);
    if (!magic_checked && out.size() >= 2) {
      magic_checked = true;
      if (IsGzip(out)) {
        inflateEnd(&stream);
        return Failed(GunzipFailure::kNested);
      }
    }
    if (status == Z_STREAM_END) {
      if (stream.avail_in == 0) break;
      if (inflateReset(&stream) != Z_OK) break;  // the next gzip member
      continue;
    }
    if (stream.avail_in == 0 && stream.avail_out != 0) {
      status = Z_BUF_ERROR;
      break;
    }
  }
  std::string zlib_message = stream.msg != nullptr ? stream.msg : "";
  inflateEnd(&stream);
  if (status == Z_STREAM_END) {
    Gunzipped done;
    done.bytes = std::move(out);
    return done;
  }
  if (status == Z_BUF_ERROR) return Failed(GunzipFailure::kTruncated);
  if (zlib_message.empty()) zlib_message = "zlib error " + std::to_string(status);
  return Failed(GunzipFailure::kCorrupt, std::move(zlib_message));
}

std::string GunzipFailureMessage(const Gunzipped& result, std::size_t max_bytes) {
  switch (result.failure) {
    case GunzipFailure::kNone:
      return {};
    case GunzipFailure::kTooLarge:
      return "decompresses to more than " + std::to_string(max_bytes) + " bytes; refused";
    case GunzipFailure::kTruncated:
      return "not a valid gzip file (truncated)";
    case GunzipFailure::kNested:
      return "a gzip file inside a gzip file; refused (one gzip layer is decoded): compress the "
             "plain text once, or send it uncompressed";
    case GunzipFailure::kCorrupt:
      break;
  }
  return "not a valid gzip file (" + result.zlib_message + ")";
}

Expected<std::string> GunzipNamed(std::string_view gzip, std::string_view name,
                                  std::size_t max_bytes) {
  Gunzipped result = Gunzip(gzip, max_bytes);
  if (result.ok()) return std::move(result.bytes);
  return Error{std::string(name) + ": " + GunzipFailureMessage(result, max_bytes)};
}

}  // namespace rio10
