#include "metrics/base/image_decode.h"

#include <spng.h>
#include <turbojpeg.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

#include "metrics/base/png_plain_decode.h"

namespace rio10 {
namespace {

static_assert(sizeof(Rgb8) == 3, "Rgb8 pixels are decoded in place as packed RGB bytes");

constexpr std::string_view kPngSignature = "\x89PNG\r\n\x1a\n";
constexpr std::string_view kJpegSignature = "\xFF\xD8\xFF";

Error Fail(std::string_view name, const std::string& what) {
  return Error{std::string(name) + ": " + what};
}

std::uint32_t BigEndian32(std::string_view bytes, std::size_t at) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < 4; ++i)
    value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
  return value;
}

// A JPEG whose main image is cut short: no end-of-image marker (FF D9) after its last
// start-of-scan marker (FF DA). Entropy-coded data stuffs every FF with 00, so these bytes are
// markers; an EXIF thumbnail's own EOI comes before the main image's SOS.
bool IsTruncatedJpeg(std::string_view text) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  std::size_t last_sos = 0, last_eoi = 0;
  for (std::size_t i = 2; i + 1 < size; ++i) {
    if (bytes[i] != 0xFF) continue;
    if (bytes[i + 1] == 0xDA) last_sos = i;
    if (bytes[i + 1] == 0xD9) last_eoi = i;
  }
  return last_sos == 0 || last_eoi < last_sos;
}

// ---- EXIF orientation, read as OpenCV 4.6's ExifReader reads it (cv::imdecode applies it) ----

// The TIFF block of an EXIF record; reads throw-free, `ok` turns false past the end (where
// OpenCV's reader throws and keeps the entries parsed so far).
class TiffReader {
 public:
  explicit TiffReader(std::string_view data) : data_(data) {
    const bool same = data.size() < 2 || data[0] == data[1];
    little_endian_ = !data.empty() && same && data[0] == 'I';
  }
  bool U16(std::size_t at, std::uint32_t& value) const {
    if (at + 1 >= data_.size()) return false;
    const std::uint32_t a = Byte(at), b = Byte(at + 1);
    value = little_endian_ ? a | (b << 8) : (a << 8) | b;
    return true;
  }
  bool U32(std::size_t at, std::uint32_t& value) const {
    if (at + 3 >= data_.size()) return false;
    const std::uint32_t a = Byte(at), b = Byte(at + 1), c = Byte(at + 2), d = Byte(at + 3);
    value = little_endian_ ? a | (b << 8) | (c << 16) | (d << 24)
                           : (a << 24) | (b << 16) | (c << 8) | d;
    return true;
  }
  std::size_t size() const { return data_.size(); }

 private:
  std::uint32_t Byte(std::size_t at) const { return static_cast<unsigned char>(data_[at]); }
  std::string_view data_;
  bool little_endian_ = false;
};

// Whether OpenCV's reader gets through the value of IFD entry `tag` at `entry` (it reads the
// values of 16 tags it knows and gives up at the first that points past the end).
bool EntryValueReadable(const TiffReader& tiff, std::uint32_t tag, std::size_t entry) {
  std::uint32_t value = 0;
  const auto rationals_at = [&](std::uint32_t count) {
    std::uint32_t offset = 0;
    if (!tiff.U32(entry + 8, offset)) return false;
    for (std::uint32_t i = 0; i < count; ++i, offset += 8) {  // uint32 arithmetic, as OpenCV's
      if (!tiff.U32(offset, value) || !tiff.U32(std::size_t{offset} + 4, value)) return false;
    }
    return true;
  };
  switch (tag) {
    case 0x010E:
    case 0x010F:
    case 0x0110:
    case 0x0131:
    case 0x0132:
    case 0x8298: {  // strings
      std::uint32_t length = 0, offset = 8;
      if (!tiff.U32(entry + 4, length)) return false;
      if (length > 4 && !tiff.U32(entry + 8, offset)) return false;
      return offset <= tiff.size() && std::size_t{offset} + length <= tiff.size();
    }
    case 0x0112:
    case 0x0128:
    case 0x0213:
      return tiff.U16(entry + 8, value);
    case 0x011A:
    case 0x011B:
      return rationals_at(1);
    case 0x013E:
      return rationals_at(2);
    case 0x013F:
    case 0x0214:
      return rationals_at(6);
    case 0x0211:
      return rationals_at(3);
    default:
      return true;
  }
}

// The orientation tag (0x0112) of IFD0, 1 (as stored) when absent or unreadable.
int ExifOrientation(std::string_view tiff_bytes) {
  const TiffReader tiff(tiff_bytes);
  std::uint32_t value = 0, ifd = 0, entries = 0;
  if (!tiff.U16(2, value) || value != 42 || !tiff.U32(4, ifd) || !tiff.U16(ifd, entries)) return 1;
  std::uint32_t entry = ifd + 2;
  for (std::uint32_t i = 0; i < entries; ++i, entry += 12) {
    std::uint32_t tag = 0;
    if (!tiff.U16(entry, tag) || !EntryValueReadable(tiff, tag, entry)) return 1;
    if (tag == 0x0112) {
      tiff.U16(std::size_t{entry} + 8, value);
      return static_cast<int>(value);
    }
  }
  return 1;
}

// The TIFF block of a JPEG's first APP1 segment before its first scan, as libjpeg saves it for
// OpenCV (which skips 6 bytes, "Exif\0\0", without looking at them); empty if none.
std::string_view JpegExifBlock(std::string_view bytes) {
  std::size_t pos = 2;
  while (pos + 4 <= bytes.size()) {
    if (static_cast<unsigned char>(bytes[pos]) != 0xFF) return {};
    const auto marker = static_cast<unsigned char>(bytes[pos + 1]);
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // no length field
      pos += 2;
      continue;
    }
    if (marker == 0xDA || marker == 0xD9) return {};
    const std::size_t length = (std::size_t{static_cast<unsigned char>(bytes[pos + 2])} << 8) |
                               static_cast<unsigned char>(bytes[pos + 3]);
    if (length < 2 || pos + 2 + length > bytes.size()) return {};
    if (marker == 0xE1) return length - 2 > 6 ? bytes.substr(pos + 4 + 6, length - 2 - 6) : "";
    pos += 2 + length;
  }
  return {};
}

// cv::imdecode's ApplyExifOrientation: 2 mirror, 3 rotate 180, 4 flip, 5 transpose,
// 6 rotate 90 clockwise, 7 transverse, 8 rotate 90 counter-clockwise; others leave it.
ColorImage Oriented(ColorImage image, int orientation) {
  if (orientation < 2 || orientation > 8) return image;
  const bool transpose = orientation >= 5;
  const bool mirror = orientation == 2 || orientation == 3 || orientation == 6 || orientation == 7;
  const bool flip = orientation == 3 || orientation == 4 || orientation == 7 || orientation == 8;
  const int width = transpose ? image.height : image.width;
  const int height = transpose ? image.width : image.height;
  ColorImage out(width, height);
  for (int row = 0; row < height; ++row) {
    const int r = flip ? height - 1 - row : row;
    for (int col = 0; col < width; ++col) {
      const int c = mirror ? width - 1 - col : col;
      out.at(col, row) = transpose ? image.at(r, c) : image.at(c, r);
    }
  }
  return out;
}

// ---- PNG through libspng ----

struct SpngDeleter {
  void operator()(spng_ctx* ctx) const { spng_ctx_free(ctx); }
};
using SpngContext = std::unique_ptr<spng_ctx, SpngDeleter>;

Error SpngError(std::string_view name, int code) {
  return Fail(name, std::string("cannot decode the PNG: ") + spng_strerror(code));
}

// Whether the chunks from the signature on run past the end of `bytes` before an IEND chunk.
bool IsCutPng(std::string_view bytes) {
  std::size_t pos = 8;
  while (pos + 12 <= bytes.size()) {
    const std::uint32_t length = BigEndian32(bytes, pos);
    if (length > bytes.size() - pos - 12) return true;
    if (bytes.substr(pos + 4, 4) == "IEND") return false;
    pos += 12 + length;
  }
  return true;
}

// SpngError, said as a truncation when the file is cut ("end of stream" alone does not say so).
Error SpngDecodeError(std::string_view bytes, std::string_view name, int code) {
  if (IsCutPng(bytes))
    return Fail(name, std::string("truncated PNG (") + spng_strerror(code) + ")");
  return SpngError(name, code);
}

// A PNG opened up to its first image data: header, palette, transparency, EXIF.
struct OpenedPng {
  std::string_view bytes;
  SpngContext ctx;
  spng_ihdr ihdr{};
  bool has_trns = false;
  PngLayout layout;
};

Expected<OpenedPng> OpenPng(std::string_view bytes, std::string_view name) {
  if (Status checked = CheckImageBytes(bytes, name, false); !checked.ok()) return checked.error();
  OpenedPng png;
  png.bytes = bytes;
  png.ctx.reset(spng_ctx_new(0));
  if (!png.ctx) return Fail(name, "out of memory for the PNG decoder");
  spng_ctx* ctx = png.ctx.get();
  // libpng's (OpenCV's) rules: a bad CRC fails a critical chunk and drops an ancillary one.
  spng_set_crc_action(ctx, SPNG_CRC_ERROR, SPNG_CRC_DISCARD);
  spng_set_chunk_limits(ctx, std::size_t{1} << 24, std::size_t{1} << 26);
  if (int e = spng_set_png_buffer(ctx, bytes.data(), bytes.size()); e) return SpngError(name, e);
  if (int e = spng_get_ihdr(ctx, &png.ihdr); e) return SpngDecodeError(bytes, name, e);
  spng_trns trns{};
  const int trns_result = spng_get_trns(ctx, &trns);
  if (trns_result != 0 && trns_result != SPNG_ECHUNKAVAIL) {
    return SpngDecodeError(bytes, name, trns_result);
  }
  png.has_trns = trns_result == 0;
  const int type = png.ihdr.color_type;
  png.layout.width = static_cast<int>(png.ihdr.width);
  png.layout.height = static_cast<int>(png.ihdr.height);
  png.layout.bit_depth = png.ihdr.bit_depth == 16 ? 16 : 8;
  png.layout.channels =
      type == SPNG_COLOR_TYPE_GRAYSCALE                                                    ? 1
      : type == SPNG_COLOR_TYPE_GRAYSCALE_ALPHA || type == SPNG_COLOR_TYPE_TRUECOLOR_ALPHA ? 4
      : png.has_trns                                                                       ? 4
                                                                                           : 3;
  return png;
}

// libspng stops at the IEND chunk's type; libpng (so OpenCV) also read its CRC and failed a
// file cut inside it. Walks the chunk lengths from the signature to the first IEND.
bool HasCompleteIend(std::string_view bytes) {
  std::size_t pos = 8;
  while (pos + 12 <= bytes.size()) {
    const std::uint32_t length = BigEndian32(bytes, pos);
    if (length > bytes.size() - pos - 12) return false;
    if (bytes.substr(pos + 4, 4) == "IEND") {
      const auto* type = reinterpret_cast<const Bytef*>(bytes.data() + pos + 4);
      return crc32(0, type, 4 + length) == BigEndian32(bytes, pos + 8 + length);
    }
    pos += 12 + length;
  }
  return false;
}

// Samples per pixel as stored: grey 1, grey + alpha 2, RGB 3, RGBA 4, palette 1 (an index).
int StoredSamples(int color_type) {
  switch (color_type) {
    case SPNG_COLOR_TYPE_GRAYSCALE_ALPHA:
      return 2;
    case SPNG_COLOR_TYPE_TRUECOLOR:
      return 3;
    case SPNG_COLOR_TYPE_TRUECOLOR_ALPHA:
      return 4;
    default:
      return 1;
  }
}

Expected<std::size_t> DecodedSizeBytes(OpenedPng& png, std::string_view name) {
  std::size_t size_bytes = 0;
  if (int e = spng_decoded_image_size(png.ctx.get(), SPNG_FMT_PNG, &size_bytes); e) {
    return SpngError(name, e);
  }
  return size_bytes;
}

// The image data as stored (SPNG_FMT_PNG: rows packed, 16-bit samples in host byte order) into
// `out` of DecodedSizeBytes, then the chunks after it up to IEND (libpng, and so OpenCV,
// failed a file that ends before IEND). A plain intact file takes the fast path
// (png_plain_decode.h, the same bytes); libspng decides on everything else.
Status DecodeStored(OpenedPng& png, std::string_view name, void* out, std::size_t size_bytes) {
  const PlainPngHeader header{png.ihdr.width, png.ihdr.height, png.ihdr.bit_depth,
                              StoredSamples(png.ihdr.color_type), png.ihdr.interlace_method != 0};
  if (DecodePlainPng(png.bytes, header, out, size_bytes)) return OkStatus();
  spng_ctx* ctx = png.ctx.get();
  if (int e = spng_decode_image(ctx, out, size_bytes, SPNG_FMT_PNG, 0); e) {
    return SpngDecodeError(png.bytes, name, e);
  }
  if (int e = spng_decode_chunks(ctx); e) return SpngDecodeError(png.bytes, name, e);
  if (!HasCompleteIend(png.bytes)) return Fail(name, "truncated PNG (its end chunk is cut)");
  return OkStatus();
}

// Every sample of the image as stored, one uint16 each (sub-byte samples unpacked, not
// scaled), row-major.
Expected<std::vector<std::uint16_t>> DecodeSamples(OpenedPng& png, std::string_view name) {
  Expected<std::size_t> size_bytes = DecodedSizeBytes(png, name);
  if (!size_bytes) return size_bytes.error();
  // Zero-filled: libspng ORs the pixels of interlaced sub-byte images into place.
  std::vector<unsigned char> decoded(*size_bytes);
  if (Status s = DecodeStored(png, name, decoded.data(), decoded.size()); !s) return s.error();
  const std::size_t width = png.ihdr.width, height = png.ihdr.height;
  const std::size_t per_row = width * StoredSamples(png.ihdr.color_type);
  const std::size_t row_bytes = *size_bytes / height;
  const int bits = png.ihdr.bit_depth;
  std::vector<std::uint16_t> samples(per_row * height);
  for (std::size_t row = 0; row < height; ++row) {
    const unsigned char* in = decoded.data() + row * row_bytes;
    std::uint16_t* out = samples.data() + row * per_row;
    if (bits == 16) {
      for (std::size_t i = 0; i < per_row; ++i) {
        std::uint16_t value;  // SPNG_FMT_PNG: host byte order
        std::memcpy(&value, in + 2 * i, 2);
        out[i] = value;
      }
    } else if (bits == 8) {
      std::copy(in, in + per_row, out);
    } else {
      const int per_byte = 8 / bits, mask = (1 << bits) - 1;
      for (std::size_t i = 0; i < per_row; ++i) {
        const int shift = 8 - bits * (1 + static_cast<int>(i % per_byte));
        out[i] = static_cast<std::uint16_t>((in[i / per_byte] >> shift) & mask);
      }
    }
  }
  return samples;
}

// libpng's png_set_expand_gray_1_2_4_to_8: 1, 2 and 4-bit grey scaled to 8 bits.
std::uint16_t GreyTo8(std::uint16_t sample, int bits) {
  switch (bits) {
    case 1:
      return static_cast<std::uint16_t>(sample * 255);
    case 2:
      return static_cast<std::uint16_t>(sample * 85);
    case 4:
      return static_cast<std::uint16_t>(sample * 17);
    default:
      return sample;
  }
}

// IMREAD_COLOR's 8-bit RGB of a PNG: libpng's png_set_strip_16 (the high byte), strip_alpha,
// palette_to_rgb (an index past the palette is black: libpng's palette has 256 zeroed
// entries), expand_gray_1_2_4_to_8, gray_to_rgb.
Expected<ColorImage> PngToColor(OpenedPng& png, std::string_view name, bool as_texture) {
  const int type = png.ihdr.color_type, bits = png.ihdr.bit_depth;
  if (as_texture && (png.layout.channels == 4 || png.has_trns)) {
    return Fail(name, "a texture with an alpha channel or transparency (" + png.layout.Describe() +
                          "); RIO10 textures are 8-bit RGB");
  }
  if (as_texture && bits == 16) {
    return Fail(name, "a 16-bit texture; RIO10 textures are 8-bit RGB");
  }
  spng_plte palette{};
  if (type == SPNG_COLOR_TYPE_INDEXED) {
    if (int e = spng_get_plte(png.ctx.get(), &palette); e) return SpngError(name, e);
  }
  ColorImage color(png.layout.width, png.layout.height);
  if (type == SPNG_COLOR_TYPE_TRUECOLOR && bits == 8) {  // stored as RGB bytes: decode in place
    Expected<std::size_t> size_bytes = DecodedSizeBytes(png, name);
    if (!size_bytes) return size_bytes.error();
    if (*size_bytes != color.pixels.size() * sizeof(Rgb8)) return Fail(name, "bad PNG row size");
    if (Status s = DecodeStored(png, name, color.pixels.data(), *size_bytes); !s) {
      return s.error();
    }
    return color;
  }
  auto samples = DecodeSamples(png, name);
  if (!samples) return samples.error();
  const int stored = StoredSamples(type);
  const auto to8 = [bits](std::uint16_t sample) {
    return static_cast<std::uint8_t>(bits == 16 ? sample >> 8 : sample);
  };
  for (std::size_t i = 0; i < color.pixels.size(); ++i) {
    const std::uint16_t* s = samples->data() + i * stored;
    if (type == SPNG_COLOR_TYPE_INDEXED) {
      const spng_plte_entry entry =
          s[0] < palette.n_entries ? palette.entries[s[0]] : spng_plte_entry{0, 0, 0, 0};
      color.pixels[i] = Rgb8{entry.red, entry.green, entry.blue};
    } else if (stored >= 3) {
      color.pixels[i] = Rgb8{to8(s[0]), to8(s[1]), to8(s[2])};
    } else {
      const std::uint8_t grey = to8(GreyTo8(s[0], bits));
      color.pixels[i] = Rgb8{grey, grey, grey};
    }
  }
  return color;
}

std::string_view PngExifBlock(const OpenedPng& png) {
  spng_exif exif{};
  if (spng_get_exif(png.ctx.get(), &exif) != 0 || exif.data == nullptr) return {};
  return std::string_view(exif.data, exif.length);
}

// ---- JPEG through TurboJPEG ----

struct TurboDeleter {
  void operator()(void* handle) const { tjDestroy(handle); }
};

// Default decompression (ISLOW DCT, fancy upsampling), as OpenCV and OpenImageIO call
// libjpeg-turbo; at most 500 progressive scans (a forged file could make decoding take hours).
Expected<ColorImage> JpegToColor(std::string_view bytes, std::string_view name, bool as_texture) {
  // A handle per image: one that failed on a damaged header misreads the next file.
  const std::unique_ptr<void, TurboDeleter> handle(tjInitDecompress());
  if (!handle) return Fail(name, "cannot start the JPEG decoder");
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const auto size = static_cast<unsigned long>(bytes.size());
  int width = 0, height = 0, subsampling = 0, colorspace = 0;
  if (tjDecompressHeader3(handle.get(), data, size, &width, &height, &subsampling, &colorspace)) {
    return Fail(name, std::string("cannot decode the JPEG: ") + tjGetErrorStr2(handle.get()));
  }
  if (colorspace == TJCS_CMYK || colorspace == TJCS_YCCK) {
    return Fail(name, "a CMYK JPEG; RIO10 images are RGB or grey");
  }
  if (width <= 0 || height <= 0 || std::uint64_t(width) * std::uint64_t(height) > kMaxImagePixels) {
    return Fail(name, "JPEG of " + std::to_string(width) + " x " + std::to_string(height) +
                          " pixels, more than any RIO10 image");
  }
  ColorImage color(width, height);
  if (tjDecompress2(handle.get(), data, size, reinterpret_cast<unsigned char*>(color.pixels.data()),
                    width, 0, height, TJPF_RGB, TJFLAG_LIMITSCANS) != 0 &&
      tjGetErrorCode(handle.get()) != TJERR_WARNING) {  // libjpeg's warnings OpenCV ignores too
    return Fail(name, std::string("cannot decode the JPEG: ") + tjGetErrorStr2(handle.get()));
  }
  if (as_texture) return color;
  return Oriented(std::move(color), ExifOrientation(JpegExifBlock(bytes)));
}

Expected<ColorImage> DecodeColor(std::string_view bytes, std::string_view name, bool as_texture) {
  if (Status checked = CheckImageBytes(bytes, name, true); !checked.ok()) return checked.error();
  if (SniffImageFormat(bytes) == ImageFormat::kJpeg) return JpegToColor(bytes, name, as_texture);
  auto png = OpenPng(bytes, name);
  if (!png) return png.error();
  const int orientation = as_texture ? 1 : ExifOrientation(PngExifBlock(*png));
  auto color = PngToColor(*png, name, as_texture);
  if (!color) return color.error();
  return Oriented(std::move(*color), orientation);
}

}  // namespace

std::optional<ImageFormat> SniffImageFormat(std::string_view bytes) {
  if (bytes.starts_with(kPngSignature)) return ImageFormat::kPng;
  if (bytes.starts_with(kJpegSignature)) return ImageFormat::kJpeg;
  return std::nullopt;
}

Status CheckImageBytes(std::string_view bytes, std::string_view name, bool jpeg_allowed) {
  const std::optional<ImageFormat> format = SniffImageFormat(bytes);
  if (format == ImageFormat::kPng) {
    if (bytes.size() < 24) return Fail(name, "truncated PNG header");
    const std::uint32_t width = BigEndian32(bytes, 16), height = BigEndian32(bytes, 20);
    if (std::uint64_t{width} * std::uint64_t{height} > kMaxImagePixels) {
      return Fail(name, "PNG of " + std::to_string(width) + " x " + std::to_string(height) +
                            " pixels, more than any RIO10 image");
    }
    return OkStatus();
  }
  if (format == ImageFormat::kJpeg && jpeg_allowed) {
    if (IsTruncatedJpeg(bytes)) {
      return Fail(name, "truncated JPEG (no end-of-image marker after the image data)");
    }
    return OkStatus();
  }
  return Fail(name, std::string("not a ") + (jpeg_allowed ? "PNG or JPEG" : "PNG") +
                        " file (its first bytes are no such signature)");
}

std::string PngLayout::Describe() const {
  return std::to_string(bit_depth) + "-bit " + std::to_string(channels) + "-channel";
}

Expected<PngLayout> ReadPngLayout(std::string_view bytes, std::string_view name) {
  auto png = OpenPng(bytes, name);
  if (!png) return png.error();
  return png->layout;
}

Expected<Image<std::uint16_t>> DecodeGreyPng(std::string_view bytes, std::string_view name) {
  Image<std::uint16_t> image;
  if (Status s = DecodeGreyPngInto(bytes, name, image); !s) return s.error();
  return image;
}

Status DecodeGreyPngInto(std::string_view bytes, std::string_view name,
                         Image<std::uint16_t>& image) {
  auto png = OpenPng(bytes, name);
  if (!png) return png.error();
  if (png->layout.channels != 1) {
    return Fail(name, "expected a single-channel PNG, found " + png->layout.Describe());
  }
  image.width = png->layout.width;
  image.height = png->layout.height;
  const int bits = png->ihdr.bit_depth;
  if (bits == 16) {  // stored as host-order uint16 by SPNG_FMT_PNG: decode in place
    Expected<std::size_t> size_bytes = DecodedSizeBytes(*png, name);
    if (!size_bytes) return size_bytes.error();
    image.pixels.resize(std::size_t(image.width) * image.height);
    if (*size_bytes != image.pixels.size() * 2) return Fail(name, "bad PNG row size");
    return DecodeStored(*png, name, image.pixels.data(), *size_bytes);
  }
  auto samples = DecodeSamples(*png, name);
  if (!samples) return samples.error();
  image.pixels = std::move(*samples);
  if (bits < 8) {
    for (std::uint16_t& sample : image.pixels) sample = GreyTo8(sample, bits);
  }
  return OkStatus();
}

Expected<ColorImage> DecodeColorImage(std::string_view bytes, std::string_view name) {
  return DecodeColor(bytes, name, false);
}

Expected<ColorImage> DecodeTextureImage(std::string_view bytes, std::string_view name) {
  return DecodeColor(bytes, name, true);
}

}  // namespace rio10
