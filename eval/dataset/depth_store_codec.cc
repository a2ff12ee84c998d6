#include "eval/dataset/depth_store_codec.h"

#include <lz4.h>
#include <lz4hc.h>
// Inlined: compiled here at -O3 the pixel checksum runs ~2x faster than through libxxhash.
#define XXH_INLINE_ALL
#include <xxhash.h>
#include <zstd.h>

#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace rio10 {

namespace {

struct CctxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct DctxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

// Frames larger than this do not fit lz4's int sizes (and are no depth map).
constexpr std::size_t kMaxFrameBytes = LZ4_MAX_INPUT_SIZE;

// planes[0..n) = low bytes, planes[n..2n) = high bytes of value(pixel), where value is the
// pixel or, with row_delta, the pixel minus the one above it (mod 2^16; row 0 unchanged).
void SplitPlanes(DepthView depth, bool row_delta, std::uint8_t* planes) {
  const std::size_t width = static_cast<std::size_t>(depth.width);
  const std::size_t n = width * static_cast<std::size_t>(depth.height);
  const std::uint16_t* pixels = depth.pixels.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t above = row_delta && i >= width ? pixels[i - width] : 0;
    const auto value = static_cast<std::uint16_t>(pixels[i] - above);
    planes[i] = static_cast<std::uint8_t>(value & 0xff);
    planes[n + i] = static_cast<std::uint8_t>(value >> 8);
  }
}

// The inverse of SplitPlanes, row by row (a row needs the finished row above).
void MergePlanes(const std::uint8_t* planes, int width, int height, bool row_delta,
                 std::uint16_t* pixels) {
  const std::size_t w = static_cast<std::size_t>(width);
  const std::size_t n = w * static_cast<std::size_t>(height);
  for (std::size_t row = 0; row < static_cast<std::size_t>(height); ++row) {
    const std::uint8_t* lo = planes + row * w;
    const std::uint8_t* hi = planes + n + row * w;
    std::uint16_t* out = pixels + row * w;
    const std::uint16_t* above = row_delta && row > 0 ? out - w : nullptr;
    std::size_t col = 0;
#if defined(__SSE2__)
    for (; col + 16 <= w; col += 16) {
      const __m128i l = _mm_loadu_si128(reinterpret_cast<const __m128i*>(lo + col));
      const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(hi + col));
      __m128i a = _mm_unpacklo_epi8(l, h);  // little-endian uint16: low byte first
      __m128i b = _mm_unpackhi_epi8(l, h);
      if (above) {
        a = _mm_add_epi16(a, _mm_loadu_si128(reinterpret_cast<const __m128i*>(above + col)));
        b = _mm_add_epi16(b, _mm_loadu_si128(reinterpret_cast<const __m128i*>(above + col + 8)));
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + col), a);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + col + 8), b);
    }
#endif
    for (; col < w; ++col) {
      const auto value = static_cast<std::uint16_t>(lo[col] | (hi[col] << 8));
      out[col] = static_cast<std::uint16_t>(value + (above ? above[col] : 0));
    }
  }
}

}  // namespace

struct DepthCodecScratch::Impl {
  GrowOnlyBuffer planes;
  std::string candidate;
  std::unique_ptr<ZSTD_CCtx, CctxDeleter> cctx;
  std::unique_ptr<ZSTD_DCtx, DctxDeleter> dctx;
};

DepthCodecScratch::DepthCodecScratch() : impl_(std::make_unique<Impl>()) {}
DepthCodecScratch::DepthCodecScratch(DepthCodecScratch&&) noexcept = default;
DepthCodecScratch& DepthCodecScratch::operator=(DepthCodecScratch&&) noexcept = default;
DepthCodecScratch::~DepthCodecScratch() = default;

std::string_view DepthCodecName(DepthCodec codec) {
  switch (codec) {
    case DepthCodec::kLz4:
      return "lz4";
    case DepthCodec::kZstd:
      return "zstd";
  }
  return "unknown";
}

std::optional<DepthCodec> ParseDepthCodec(std::string_view name) {
  if (name == "lz4") return DepthCodec::kLz4;
  if (name == "zstd") return DepthCodec::kZstd;
  return std::nullopt;
}

std::optional<std::string> CheckDepthCodecLevel(const DepthCodecOptions& options) {
  const int level = options.level;
  const bool ok = level == -1 || (options.codec == DepthCodec::kLz4
                                      ? level == 0 || (level >= 3 && level <= LZ4HC_CLEVEL_MAX)
                                      : level >= 0 && level <= 19);
  if (ok) return std::nullopt;
  return "level " + std::to_string(level) + " is out of range for " +
         std::string(DepthCodecName(options.codec)) +
         (options.codec == DepthCodec::kLz4 ? " (0 = fast, 3..12 = LZ4HC, -1 = 4)"
                                            : " (1..19, -1 = 1)");
}

std::uint64_t DepthPixelChecksum(const std::uint16_t* pixels, std::size_t count) {
  return XXH3_64bits(pixels, count * sizeof(std::uint16_t));
}

namespace {

constexpr int kDefaultLz4Level = 4;  // LZ4HC

int EffectiveLevel(const DepthCodecOptions& options) {
  if (options.codec == DepthCodec::kLz4) {
    return options.level == -1 ? kDefaultLz4Level : options.level;
  }
  return options.level > 0 ? options.level : 1;
}

Status Compress(const std::uint8_t* planes, std::size_t bytes, const DepthCodecOptions& options,
                DepthCodecScratch::Impl& scratch, std::string* out) {
  if (options.codec == DepthCodec::kLz4) {
    const int source = static_cast<int>(bytes);
    out->resize(static_cast<std::size_t>(LZ4_compressBound(source)));
    const auto* src = reinterpret_cast<const char*>(planes);
    const int capacity = static_cast<int>(out->size());
    const int level = EffectiveLevel(options);
    const int n = level == 0 ? LZ4_compress_default(src, out->data(), source, capacity)
                             : LZ4_compress_HC(src, out->data(), source, capacity, level);
    if (n <= 0) return Error{"lz4: compression failed"};
    out->resize(static_cast<std::size_t>(n));
    return OkStatus();
  }
  if (!scratch.cctx) scratch.cctx.reset(ZSTD_createCCtx());
  out->resize(ZSTD_compressBound(bytes));
  const std::size_t n = ZSTD_compressCCtx(scratch.cctx.get(), out->data(), out->size(), planes,
                                          bytes, EffectiveLevel(options));
  if (ZSTD_isError(n)) return Error{std::string("zstd: ") + ZSTD_getErrorName(n)};
  out->resize(n);
  return OkStatus();
}

}  // namespace

Status EncodeDepth(DepthView depth, const DepthCodecOptions& options, DepthCodecScratch* scratch,
                   EncodedDepth* out) {
  if (auto why = CheckDepthCodecLevel(options)) return Error{*why};
  const std::size_t pixels = depth.pixels.size();
  const std::size_t bytes = pixels * sizeof(std::uint16_t);
  if (bytes > kMaxFrameBytes) {
    return Error{"depth map of " + std::to_string(depth.width) + " x " +
                 std::to_string(depth.height) + " pixels is too large for the depth store"};
  }
  DepthCodecScratch::Impl& s = scratch->impl();
  std::uint8_t* planes = s.planes.Get(bytes);
  out->checksum = DepthPixelChecksum(depth.pixels.data(), pixels);
  // The transform is chosen by the sizes fast lz4 gives (cheap next to LZ4HC or zstd): row
  // deltas win big on smooth surfaces, plain planes on noise. Row deltas are kept only when they
  // save at least 1/16 of the bytes; lz4 cannot entropy-code, so this also keeps zstd from
  // Huffman-coding a noisy low plane for a marginal gain (decodes ~4x slower than raw literals).
  const DepthCodecOptions fast_lz4{DepthCodec::kLz4, 0};
  const bool final_is_fast_lz4 = options.codec == DepthCodec::kLz4 && EffectiveLevel(options) == 0;
  SplitPlanes(depth, false, planes);
  if (auto st = Compress(planes, bytes, fast_lz4, s, &out->bytes); !st) return st;
  out->transform = DepthTransform::kBytePlanes;
  bool planes_hold_deltas = false;
  if (depth.height > 1) {
    SplitPlanes(depth, true, planes);
    planes_hold_deltas = true;
    if (auto st = Compress(planes, bytes, fast_lz4, s, &s.candidate); !st) return st;
    if (s.candidate.size() < out->bytes.size() - out->bytes.size() / 16) {
      std::swap(s.candidate, out->bytes);
      out->transform = DepthTransform::kRowDeltaBytePlanes;
    }
  }
  if (!final_is_fast_lz4) {
    const bool deltas = out->transform == DepthTransform::kRowDeltaBytePlanes;
    if (deltas != planes_hold_deltas) SplitPlanes(depth, deltas, planes);
    if (auto st = Compress(planes, bytes, options, s, &out->bytes); !st) return st;
  }
  return OkStatus();
}

Status DecodeDepth(std::string_view bytes, DepthCodec codec, DepthTransform transform, int width,
                   int height, DepthCodecScratch* scratch, DepthImage* depth_mm) {
  if (width < 0 || height < 0) return Error{"negative size"};
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const std::size_t raw_bytes = pixels * sizeof(std::uint16_t);
  if (raw_bytes > kMaxFrameBytes) return Error{"frame size out of range"};
  if (transform != DepthTransform::kBytePlanes &&
      transform != DepthTransform::kRowDeltaBytePlanes) {
    return Error{"unknown frame transform " +
                 std::to_string(static_cast<std::uint32_t>(transform))};
  }
  DepthCodecScratch::Impl& s = scratch->impl();
  std::uint8_t* planes = s.planes.Get(raw_bytes);
  if (codec == DepthCodec::kLz4) {
    if (bytes.size() > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE)) return Error{"lz4: too large"};
    const int n = LZ4_decompress_safe(bytes.data(), reinterpret_cast<char*>(planes),
                                      static_cast<int>(bytes.size()), static_cast<int>(raw_bytes));
    if (n < 0) return Error{"lz4: corrupt data"};
    if (static_cast<std::size_t>(n) != raw_bytes) return Error{"size mismatch"};
  } else if (codec == DepthCodec::kZstd) {
    if (!s.dctx) s.dctx.reset(ZSTD_createDCtx());
    const std::size_t n =
        ZSTD_decompressDCtx(s.dctx.get(), planes, raw_bytes, bytes.data(), bytes.size());
    if (ZSTD_isError(n)) return Error{std::string("zstd: ") + ZSTD_getErrorName(n)};
    if (n != raw_bytes) return Error{"size mismatch"};
  } else {
    return Error{"unknown codec " + std::to_string(static_cast<std::uint32_t>(codec))};
  }
  depth_mm->width = width;
  depth_mm->height = height;
  depth_mm->pixels.resize(pixels);
  MergePlanes(planes, width, height, transform == DepthTransform::kRowDeltaBytePlanes,
              depth_mm->pixels.data());
  return OkStatus();
}

}  // namespace rio10
