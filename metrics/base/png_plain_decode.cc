#include "metrics/base/png_plain_decode.h"

#include <libdeflate.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

namespace rio10 {
namespace {

static_assert(std::endian::native == std::endian::little,
              "16-bit samples are swapped to host order");

std::uint32_t BigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

// ---- the PNG row filters (the PNG standard, section 9), undone in place ----
// `row` of `bytes` bytes (whole pixels), `prior` the row above already unfiltered (zeros above
// the first), kBpp bytes a pixel; the left neighbours of the kBpp byte lanes are kept in
// registers (reloading a byte just stored costs a store-to-load forward in the serial chain).

template <std::size_t kBpp>
void UnfilterSub(unsigned char* row, std::size_t bytes) {
  unsigned left[kBpp];
  for (std::size_t j = 0; j < kBpp; ++j) left[j] = row[j];
  for (std::size_t i = kBpp; i < bytes; i += kBpp) {
    for (std::size_t j = 0; j < kBpp; ++j) {
      left[j] = (row[i + j] + left[j]) & 0xFF;
      row[i + j] = static_cast<unsigned char>(left[j]);
    }
  }
}

void UnfilterUp(unsigned char* row, const unsigned char* prior, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) row[i] = static_cast<unsigned char>(row[i] + prior[i]);
}

template <std::size_t kBpp>
void UnfilterAverage(unsigned char* row, const unsigned char* prior, std::size_t bytes) {
  unsigned left[kBpp];
  for (std::size_t j = 0; j < kBpp; ++j) {
    left[j] = (row[j] + (prior[j] >> 1)) & 0xFF;
    row[j] = static_cast<unsigned char>(left[j]);
  }
  for (std::size_t i = kBpp; i < bytes; i += kBpp) {
    for (std::size_t j = 0; j < kBpp; ++j) {
      left[j] = (row[i + j] + ((left[j] + prior[i + j]) >> 1)) & 0xFF;
      row[i + j] = static_cast<unsigned char>(left[j]);
    }
  }
}

// Paeth's choice as thresholds on t = a - c, with D = b - c fixed by the row above: for D >= 0
// it is a when t >= D or t <= -2D, else b when 2t >= -D, else c (mirrored for D < 0, t and D
// negated; u = t or -t, E = |D|). Everything but the last steps is known before the left byte
// a: the serial chain from one byte to the next is an xor, a subtraction, compares and selects.
// (Precomputing these for a whole row in SIMD and loading them back in the serial loop was
// measured slower: 1.69 against 1.30 ms a depth map.)
struct PaethAbove {
  int b, c, flip, c_shifted, b_threshold;
  unsigned bound;
};

// With v = u + 2E - 1 = (a ^ flip) - c_shifted: not a when v < 3E - 1 (unsigned; never when
// E = 0, bound 0), then b when 2u >= -E, i.e. u >= -floor(E / 2), i.e. v >= b_threshold.
inline PaethAbove PaethSetup(int b, int c) {
  const int d = b - c, flip = d >> 31, e = (d ^ flip) - flip;  // flip: -1 when D < 0
  const int k1 = 2 * e - 1;
  return {b, c, flip, (c ^ flip) - k1, k1 - (e >> 1), e ? static_cast<unsigned>(3 * e - 1) : 0u};
}

inline int PaethPick(const PaethAbove& above, int a) {
  const int v = (a ^ above.flip) - above.c_shifted;  // (a ^ flip) - (c ^ flip) is u
  const int b_or_c = v >= above.b_threshold ? above.b : above.c;
  return static_cast<unsigned>(v) < above.bound ? b_or_c : a;
}

template <std::size_t kBpp>
void UnfilterPaeth(unsigned char* row, const unsigned char* prior, std::size_t bytes) {
  int left[kBpp], up_left[kBpp];
  for (std::size_t j = 0; j < kBpp; ++j) {
    left[j] = row[j] = static_cast<unsigned char>(row[j] + prior[j]);  // Paeth(0, b, 0) = b
    up_left[j] = prior[j];
  }
  for (std::size_t i = kBpp; i < bytes; i += kBpp) {
    for (std::size_t j = 0; j < kBpp; ++j) {
      const int up = prior[i + j];
      const PaethAbove above = PaethSetup(up, up_left[j]);
      left[j] = static_cast<unsigned char>(row[i + j] + PaethPick(above, left[j]));
      row[i + j] = static_cast<unsigned char>(left[j]);
      up_left[j] = up;
    }
  }
}

template <std::size_t kBpp>
bool UnfilterFixed(int filter, unsigned char* row, const unsigned char* prior, std::size_t bytes) {
  switch (filter) {
    case 0:
      return true;
    case 1:
      UnfilterSub<kBpp>(row, bytes);
      return true;
    case 2:
      UnfilterUp(row, prior, bytes);
      return true;
    case 3:
      UnfilterAverage<kBpp>(row, prior, bytes);
      return true;
    case 4:
      UnfilterPaeth<kBpp>(row, prior, bytes);
      return true;
    default:
      return false;
  }
}

// ---- the image data ----

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// One decompressor a thread (allocating one costs more than inflating a small image).
libdeflate_decompressor* ThreadDecompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> decompressor(
      libdeflate_alloc_decompressor());
  return decompressor.get();
}

// Dataset-size images reuse a thread's buffers (a fresh 1 MB costs as much in page faults as
// inflating into it); larger ones (textures) get their own.
constexpr std::size_t kReusedBytes = std::size_t{16} << 20;

// The zlib stream of `png`: the one IDAT's bytes in place, or several IDATs' concatenated into
// `reused` (`own` past kReusedBytes); empty unless the file is one of the plain forms the
// header comment lists.
std::string_view ImageDataStream(std::string_view png, std::vector<unsigned char>& reused,
                                 std::vector<unsigned char>& own) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(png.data());
  const std::size_t size = png.size();
  std::size_t pos = 8, first_idat = 0, idat_count = 0, stream_bytes = 0;
  std::string_view single;
  bool in_image_data = false;
  // First pass: every chunk's CRC and the chunk order; the IDATs counted.
  while (true) {
    if (pos + 12 > size) return {};
    const std::uint32_t length = BigEndian32(bytes + pos);
    if (length > 0x7FFFFFFFu || length > size - pos - 12) return {};
    const unsigned char* type = bytes + pos + 4;
    if (libdeflate_crc32(0, type, 4 + length) != BigEndian32(type + 4 + length)) return {};
    const std::size_t chunk_at = pos;
    pos += 12 + length;
    if (std::memcmp(type, "IEND", 4) == 0) {
      if (!in_image_data || length != 0 || pos != size || stream_bytes == 0) return {};
      break;
    }
    if (std::memcmp(type, "IDAT", 4) != 0) {
      if (in_image_data) return {};  // a chunk between or after the IDATs: libspng's call
      continue;
    }
    if (!in_image_data) first_idat = chunk_at;
    in_image_data = true;
    if (length == 0) continue;
    ++idat_count;
    stream_bytes += length;
    single = png.substr(chunk_at + 8, length);
  }
  if (idat_count == 1) return single;
  std::vector<unsigned char>& into = stream_bytes <= kReusedBytes ? reused : own;
  into.resize(stream_bytes);
  std::size_t at = 0;
  for (pos = first_idat; at < stream_bytes;) {
    const std::uint32_t length = BigEndian32(bytes + pos);
    if (std::memcmp(bytes + pos + 4, "IDAT", 4) == 0) {
      std::memcpy(into.data() + at, bytes + pos + 8, length);
      at += length;
    }
    pos += 12 + length;
  }
  return std::string_view(reinterpret_cast<const char*>(into.data()), stream_bytes);
}

// Inflates `stream` into exactly `raw`: true only when the zlib stream has a 32 KiB window
// (CINFO 7) and no preset dictionary, its Adler-32 is right (libdeflate checks it), it ends
// exactly at the end of `stream` and it holds exactly raw.size() bytes.
bool Inflate(std::string_view stream, std::vector<unsigned char>& raw) {
  if (stream.size() < 2 || static_cast<unsigned char>(stream[0]) != 0x78 ||
      (static_cast<unsigned char>(stream[1]) & 0x20) != 0) {
    return false;
  }
  libdeflate_decompressor* decompressor = ThreadDecompressor();
  if (decompressor == nullptr) return false;
  std::size_t in_bytes = 0, out_bytes = 0;
  const libdeflate_result result = libdeflate_zlib_decompress_ex(
      decompressor, stream.data(), stream.size(), raw.data(), raw.size(), &in_bytes, &out_bytes);
  return result == LIBDEFLATE_SUCCESS && in_bytes == stream.size() && out_bytes == raw.size();
}

}  // namespace

bool UnfilterPngRow(int filter, unsigned char* row, const unsigned char* prior, std::size_t bytes,
                    std::size_t bpp) {
  if (bytes == 0 || bytes % bpp != 0) return false;
  switch (bpp) {
    case 1:
      return UnfilterFixed<1>(filter, row, prior, bytes);
    case 2:
      return UnfilterFixed<2>(filter, row, prior, bytes);
    case 3:
      return UnfilterFixed<3>(filter, row, prior, bytes);
    case 4:
      return UnfilterFixed<4>(filter, row, prior, bytes);
    case 6:
      return UnfilterFixed<6>(filter, row, prior, bytes);
    case 8:
      return UnfilterFixed<8>(filter, row, prior, bytes);
    default:
      return false;
  }
}

int PaethPredictor(int a, int b, int c) { return PaethPick(PaethSetup(b, c), a); }

bool DecodePlainPng(std::string_view png, const PlainPngHeader& header, void* out,
                    std::size_t size_bytes) {
  if (header.interlaced || header.width == 0 || header.height == 0) return false;
  const std::size_t bits_per_pixel = std::size_t(header.samples_per_pixel) * header.bit_depth;
  const std::size_t row_bytes = (header.width * bits_per_pixel + 7) / 8;
  const std::size_t bpp = bits_per_pixel < 8 ? 1 : bits_per_pixel / 8;
  if (row_bytes * header.height != size_bytes) return false;
  thread_local std::vector<unsigned char> reused_stream, reused;
  std::vector<unsigned char> own_stream, own;
  const std::string_view stream = ImageDataStream(png, reused_stream, own_stream);
  if (stream.empty()) return false;
  const std::size_t raw_bytes = (row_bytes + 1) * header.height;
  std::vector<unsigned char>& raw = raw_bytes <= kReusedBytes ? reused : own;
  raw.resize(raw_bytes);
  if (!Inflate(stream, raw)) return false;
  const std::vector<unsigned char> zeros(row_bytes, 0);
  const unsigned char* prior = zeros.data();
  auto* dest = static_cast<unsigned char*>(out);
  for (std::size_t row = 0; row < header.height; ++row) {
    unsigned char* line = raw.data() + row * (row_bytes + 1);
    if (!UnfilterPngRow(line[0], line + 1, prior, row_bytes, bpp)) return false;
    const unsigned char* from = line + 1;
    unsigned char* to = dest + row * row_bytes;
    if (header.bit_depth == 16) {  // big-endian as stored: swapped (a loop that vectorises)
      for (std::size_t i = 0; i + 1 < row_bytes; i += 2) {
        to[i] = from[i + 1];
        to[i + 1] = from[i];
      }
    } else {
      std::memcpy(to, from, row_bytes);
    }
    prior = from;
  }
  return true;
}

}  // namespace rio10
