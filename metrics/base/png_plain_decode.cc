#include "metrics/base/png_plain_decode.h"

#define ZLIB_CONST  // next_in of const bytes
#include <zlib.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "metrics/base/adler32.h"

namespace rio10 {
namespace {

static_assert(std::endian::native == std::endian::little,
              "16-bit samples are swapped to host order");

std::uint32_t BigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

struct InflateStream {
  z_stream z{};
  bool open = false;
  ~InflateStream() {
    if (open) inflateEnd(&z);
  }
};

// The PNG row filters (the PNG standard, section 9) undone in place on `row` of `bytes` bytes,
// `prior` the row above already unfiltered (zeros above the first), `bpp` bytes a pixel (at least
// 1).
void UnfilterSub(unsigned char* row, std::size_t bytes, std::size_t bpp) {
  for (std::size_t i = bpp; i < bytes; ++i)
    row[i] = static_cast<unsigned char>(row[i] + row[i - bpp]);
}

void UnfilterUp(unsigned char* row, const unsigned char* prior, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) row[i] = static_cast<unsigned char>(row[i] + prior[i]);
}

void UnfilterAverage(unsigned char* row, const unsigned char* prior, std::size_t bytes,
                     std::size_t bpp) {
  for (std::size_t i = 0; i < bpp && i < bytes; ++i)
    row[i] = static_cast<unsigned char>(row[i] + (prior[i] >> 1));
  for (std::size_t i = bpp; i < bytes; ++i)
    row[i] = static_cast<unsigned char>(row[i] + ((row[i - bpp] + prior[i]) >> 1));
}

// Paeth's choice as thresholds on t = a - c, with D = b - c fixed by the row above: for D >= 0
// it is a when t >= D or t <= -2D, else b when 2t >= -D, else c (mirrored for D < 0, t and D
// negated; u = t or -t, E = |D|). Everything but the last steps is known before the left byte
// a: the serial chain from one byte to the next is an xor, a subtraction, compares and selects.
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

inline int Paeth(int a, int b, int c) { return PaethPick(PaethSetup(b, c), a); }

// Paeth with the left and upper-left bytes of each of the `kBpp` byte lanes kept in registers
// (reloading a byte just stored costs a store-to-load forward in the serial chain).
template <std::size_t kBpp>
void UnfilterPaethFixed(unsigned char* row, const unsigned char* prior, std::size_t bytes) {
  int left[kBpp], up_left[kBpp];
  for (std::size_t j = 0; j < kBpp; ++j) {
    left[j] = row[j] = static_cast<unsigned char>(row[j] + prior[j]);
    up_left[j] = prior[j];
  }
  for (std::size_t i = kBpp; i + kBpp <= bytes; i += kBpp) {
    for (std::size_t j = 0; j < kBpp; ++j) {
      const int up = prior[i + j];
      const PaethAbove above = PaethSetup(up, up_left[j]);
      left[j] = static_cast<unsigned char>(row[i + j] + PaethPick(above, left[j]));
      row[i + j] = static_cast<unsigned char>(left[j]);
      up_left[j] = up;
    }
  }
}

void UnfilterPaeth(unsigned char* row, const unsigned char* prior, std::size_t bytes,
                   std::size_t bpp) {
  if (bytes % bpp == 0 && bytes >= bpp) {  // whole pixels (bytes-wide samples)
    if (bpp == 2) return UnfilterPaethFixed<2>(row, prior, bytes);
    if (bpp == 1) return UnfilterPaethFixed<1>(row, prior, bytes);
    if (bpp == 3) return UnfilterPaethFixed<3>(row, prior, bytes);
    if (bpp == 4) return UnfilterPaethFixed<4>(row, prior, bytes);
  }
  for (std::size_t i = 0; i < bpp && i < bytes; ++i)
    row[i] = static_cast<unsigned char>(row[i] + prior[i]);  // Paeth(0, b, 0) = b
  for (std::size_t i = bpp; i < bytes; ++i) {
    row[i] = static_cast<unsigned char>(row[i] + Paeth(row[i - bpp], prior[i], prior[i - bpp]));
  }
}

bool Unfilter(unsigned char filter, unsigned char* row, const unsigned char* prior,
              std::size_t bytes, std::size_t bpp) {
  switch (filter) {
    case 0:
      return true;
    case 1:
      UnfilterSub(row, bytes, bpp);
      return true;
    case 2:
      UnfilterUp(row, prior, bytes);
      return true;
    case 3:
      UnfilterAverage(row, prior, bytes, bpp);
      return true;
    case 4:
      UnfilterPaeth(row, prior, bytes, bpp);
      return true;
    default:
      return false;
  }
}

// Inflates the IDAT run of `png` into `raw` (exactly its size, plus one byte of slack that must
// stay unwritten); false unless the file is one of the plain forms the header comment lists.
bool InflateImageData(std::string_view png, std::vector<unsigned char>& raw) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(png.data());
  const std::size_t size = png.size();
  InflateStream stream;
  stream.z.next_out = raw.data();
  stream.z.avail_out = static_cast<uInt>(raw.size());
  if (raw.size() != stream.z.avail_out) return false;  // more than zlib's one-call output
  bool in_image_data = false, ended = false, header_checked = false;
  std::uint32_t trailer = 0;
  std::size_t pos = 8;
  while (pos + 12 <= size) {
    const std::uint32_t length = BigEndian32(bytes + pos);
    if (length > 0x7FFFFFFFu || length > size - pos - 12) return false;
    const unsigned char* type = bytes + pos + 4;
    const unsigned char* data = type + 4;
    if (crc32(0, type, 4 + length) != BigEndian32(data + length)) return false;
    pos += 12 + length;
    const bool idat = std::memcmp(type, "IDAT", 4) == 0;
    if (std::memcmp(type, "IEND", 4) == 0) {
      return in_image_data && ended && length == 0 && pos == size;
    }
    if (!idat) {
      if (in_image_data) return false;  // a chunk between or after the IDATs: libspng's call
      continue;
    }
    in_image_data = true;
    if (length == 0) continue;
    if (ended) return false;
    if (!header_checked) {
      // Deflate with a 32 KiB window (CINFO 7) and no preset dictionary; zlib checks the rest.
      if (length < 2 || data[0] != 0x78 || (data[1] & 0x20) != 0) return false;
      if (inflateInit(&stream.z) != Z_OK) return false;
      stream.open = true;
      // The Adler-32 is checked below, vectorised (zlib's own loop is a third of inflating).
      if (inflateValidate(&stream.z, 0) != Z_OK) return false;
      header_checked = true;
    }
    // The stream's last 4 bytes, its Adler-32, whichever chunks they are in.
    for (std::uint32_t i = length >= 4 ? length - 4 : 0; i < length; ++i) {
      trailer = (trailer << 8) | data[i];
    }
    stream.z.next_in = data;
    stream.z.avail_in = length;
    const int result = inflate(&stream.z, Z_NO_FLUSH);
    if (result == Z_STREAM_END) {
      // Adler-32 checked by zlib; the stream must end with the chunk and fill the image.
      if (stream.z.avail_in != 0 || stream.z.avail_out != 1) return false;
      if (Adler32(1, raw.data(), raw.size() - 1) != trailer) return false;
      ended = true;
    } else if (result != Z_OK || stream.z.avail_in != 0 || stream.z.avail_out == 0) {
      return false;
    }
  }
  return false;
}

}  // namespace

int PaethPredictor(int a, int b, int c) { return Paeth(a, b, c); }

bool DecodePlainPng(std::string_view png, const PlainPngHeader& header, void* out,
                    std::size_t size_bytes) {
  if (header.interlaced || header.width == 0 || header.height == 0) return false;
  const std::size_t bits_per_pixel = std::size_t(header.samples_per_pixel) * header.bit_depth;
  const std::size_t row_bytes = (header.width * bits_per_pixel + 7) / 8;
  const std::size_t bpp = bits_per_pixel < 8 ? 1 : bits_per_pixel / 8;
  if (row_bytes * header.height != size_bytes) return false;
  // Dataset-size images reuse a thread's buffer (a fresh 1 MB costs as much in page faults as
  // inflating into it); larger ones (textures) get their own.
  constexpr std::size_t kReusedBytes = std::size_t{16} << 20;
  thread_local std::vector<unsigned char> reused;
  std::vector<unsigned char> own;
  const std::size_t raw_bytes = (row_bytes + 1) * header.height + 1;
  std::vector<unsigned char>& raw = raw_bytes <= kReusedBytes ? reused : own;
  raw.resize(raw_bytes);
  if (!InflateImageData(png, raw)) return false;
  const std::vector<unsigned char> zeros(row_bytes, 0);
  const unsigned char* prior = zeros.data();
  auto* dest = static_cast<unsigned char*>(out);
  for (std::size_t row = 0; row < header.height; ++row) {
    unsigned char* line = raw.data() + row * (row_bytes + 1);
    if (!Unfilter(line[0], line + 1, prior, row_bytes, bpp)) return false;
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
