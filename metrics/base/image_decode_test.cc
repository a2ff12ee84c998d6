#include "metrics/base/image_decode.h"

#include <gtest/gtest.h>
#include <turbojpeg.h>
#include <zlib.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "tests/testing/fixture_files.h"
#include "tests/testing/reference_decode.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using namespace std::string_literals;
using testing::OpenCvColor;
using testing::OpenCvUnchangedDecode;

// ---- test encoders: every PNG kind written by hand (libpng-independent), JPEGs by TurboJPEG ----

std::string BigEndian(std::uint32_t value) {
  return {static_cast<char>(value >> 24), static_cast<char>(value >> 16),
          static_cast<char>(value >> 8), static_cast<char>(value)};
}

std::string Chunk(std::string_view type, std::string_view data) {
  std::string body = std::string(type) + std::string(data);
  const auto crc = crc32(0, reinterpret_cast<const Bytef*>(body.data()), body.size());
  return BigEndian(static_cast<std::uint32_t>(data.size())) + body +
         BigEndian(static_cast<std::uint32_t>(crc));
}

int SamplesPerPixel(int color_type) {
  return color_type == 4 ? 2 : color_type == 2 ? 3 : color_type == 6 ? 4 : 1;
}

struct PngSpec {
  int width = 37;
  int height = 23;
  int bit_depth = 8;
  int color_type = 0;  // 0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGBA
  bool interlaced = false;
  std::vector<std::uint16_t> samples;  // SamplesPerPixel per pixel, row-major
  int palette_entries = 0;
  std::string trns;                // tRNS chunk data, none when empty
  std::string chunks_before_idat;  // whole chunks
  bool one_idat = false;           // else the stream is split over two IDAT chunks
  int zlib_level = 6;
  int filter = 0;  // the row filter of every row (0-4), or row r uses r % 5 (-1), r / 3 % 5 (-2)
};

std::uint32_t Lcg(std::uint32_t& state) {
  state = state * 1664525u + 1013904223u;
  return state >> 8;
}

// Samples mixing a gradient and noise, within the bit depth (palette indices within `limit`).
PngSpec MakePngSpec(int color_type, int bit_depth, bool interlaced, std::uint32_t seed = 7) {
  PngSpec spec;
  spec.color_type = color_type;
  spec.bit_depth = bit_depth;
  spec.interlaced = interlaced;
  const std::uint32_t max = (1u << bit_depth) - 1;
  const int per_pixel = SamplesPerPixel(color_type);
  if (color_type == 3) spec.palette_entries = std::min<int>(1 << bit_depth, 200);
  for (int row = 0; row < spec.height; ++row) {
    for (int col = 0; col < spec.width; ++col) {
      for (int s = 0; s < per_pixel; ++s) {
        std::uint32_t value =
            (static_cast<std::uint32_t>(col * 7 + row * 13 + s * 50) << 8) ^ (Lcg(seed) & 0xFFFF);
        value = color_type == 3 ? value % spec.palette_entries : value & max;
        spec.samples.push_back(static_cast<std::uint16_t>(value));
      }
    }
  }
  return spec;
}

// PNG row filter `filter` (spec section 9) of `line` given the unfiltered row above.
std::string FilterRow(int filter, const std::string& line, const std::string& prior, int bpp) {
  const auto at = [](const std::string& s, long i) {
    return i < 0 ? 0 : static_cast<int>(static_cast<unsigned char>(s[i]));
  };
  std::string out(line.size(), '\0');
  for (long i = 0; i < static_cast<long>(line.size()); ++i) {
    const int a = at(line, i - bpp), b = at(prior, i), c = i >= bpp ? at(prior, i - bpp) : 0;
    int predictor = 0;
    if (filter == 1) predictor = a;
    if (filter == 2) predictor = b;
    if (filter == 3) predictor = (a + b) / 2;
    if (filter == 4) {
      const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
      predictor = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
    }
    out[i] = static_cast<char>(at(line, i) - predictor);
  }
  return out;
}

std::string EncodePng(const PngSpec& spec) {
  std::string ihdr = BigEndian(spec.width) + BigEndian(spec.height);
  ihdr += {static_cast<char>(spec.bit_depth), static_cast<char>(spec.color_type), 0, 0,
           static_cast<char>(spec.interlaced ? 1 : 0)};
  std::string png = "\x89PNG\r\n\x1a\n" + Chunk("IHDR", ihdr);
  if (spec.color_type == 3) {
    std::string plte;
    for (int i = 0; i < spec.palette_entries; ++i) {
      plte += {static_cast<char>(i * 37), static_cast<char>(255 - i), static_cast<char>(i * i)};
    }
    png += Chunk("PLTE", plte);
  }
  if (!spec.trns.empty()) png += Chunk("tRNS", spec.trns);
  png += spec.chunks_before_idat;
  const int per_pixel = SamplesPerPixel(spec.color_type);
  struct Pass {
    int x0, y0, dx, dy;
  };
  const std::vector<Pass> passes =
      spec.interlaced ? std::vector<Pass>{{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                          {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}}
                      : std::vector<Pass>{{0, 0, 1, 1}};
  std::string raw;
  for (const Pass& pass : passes) {
    if (pass.x0 >= spec.width || pass.y0 >= spec.height) continue;
    std::string prior;  // the pass's previous row, unfiltered (zeros above the first)
    for (int row = pass.y0; row < spec.height; row += pass.dy) {
      const int filter = spec.filter >= 0 ? spec.filter : spec.filter == -1 ? row % 5 : row / 3 % 5;
      const std::size_t line_begin = raw.size();
      int bits_used = 0;
      unsigned char partial = 0;
      for (int col = pass.x0; col < spec.width; col += pass.dx) {
        for (int s = 0; s < per_pixel; ++s) {
          const std::uint16_t v =
              spec.samples[(std::size_t(row) * spec.width + col) * per_pixel + s];
          if (spec.bit_depth == 16) {
            raw += {static_cast<char>(v >> 8), static_cast<char>(v & 0xFF)};
          } else if (spec.bit_depth == 8) {
            raw += static_cast<char>(v);
          } else {
            partial = static_cast<unsigned char>(partial | (v << (8 - spec.bit_depth - bits_used)));
            bits_used += spec.bit_depth;
            if (bits_used == 8) {
              raw += static_cast<char>(partial);
              partial = 0;
              bits_used = 0;
            }
          }
        }
      }
      if (bits_used > 0) raw += static_cast<char>(partial);
      const std::string line = raw.substr(line_begin);
      raw.resize(line_begin);
      raw += static_cast<char>(filter);
      raw += FilterRow(filter, line, prior.empty() ? std::string(line.size(), '\0') : prior,
                       std::max(1, per_pixel * spec.bit_depth / 8));
      prior = line;
    }
  }
  uLongf size = compressBound(raw.size());
  std::string z(size, '\0');
  compress2(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
            raw.size(), spec.zlib_level);
  z.resize(size);
  // Two IDAT chunks: the stream continues across chunks.
  if (spec.one_idat) {
    png += Chunk("IDAT", z);
  } else {
    png += Chunk("IDAT", z.substr(0, z.size() / 2)) + Chunk("IDAT", z.substr(z.size() / 2));
  }
  return png + Chunk("IEND", "");
}

ColorImage TestPicture(int width, int height, std::uint32_t seed = 3) {
  ColorImage image(width, height);
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const std::uint32_t noise = Lcg(seed);
      image.at(col, row) = Rgb8{static_cast<std::uint8_t>(col * 255 / width + (noise & 15)),
                                static_cast<std::uint8_t>(row * 255 / height),
                                static_cast<std::uint8_t>((col * row + (noise >> 8)) & 0xFF)};
    }
  }
  return image;
}

std::string EncodeJpeg(const ColorImage& image, int subsampling, int quality, int flags,
                       int pixel_format = TJPF_RGB) {
  tjhandle handle = tjInitCompress();
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  std::vector<unsigned char> cmyk;
  const unsigned char* source = reinterpret_cast<const unsigned char*>(image.pixels.data());
  if (pixel_format == TJPF_CMYK) {
    for (const Rgb8& p : image.pixels) cmyk.insert(cmyk.end(), {p.r, p.g, p.b, 40});
    source = cmyk.data();
  }
  const int result = tjCompress2(handle, source, image.width, 0, image.height, pixel_format,
                                 &buffer, &size, subsampling, quality, flags);
  std::string jpeg = result == 0 ? std::string(reinterpret_cast<char*>(buffer), size) : "";
  tjFree(buffer);
  tjDestroy(handle);
  return jpeg;
}

// A TIFF block with one IFD0 entry: orientation `value` (type SHORT).
std::string OrientationTiff(int value, bool little_endian) {
  const auto u16 = [&](int v) {
    return little_endian ? std::string{static_cast<char>(v & 0xFF), static_cast<char>(v >> 8)}
                         : std::string{static_cast<char>(v >> 8), static_cast<char>(v & 0xFF)};
  };
  const auto u32 = [&](std::uint32_t v) {
    return little_endian ? u16(v & 0xFFFF) + u16(v >> 16) : u16(v >> 16) + u16(v & 0xFFFF);
  };
  return std::string(little_endian ? "II" : "MM") + u16(42) + u32(8) + u16(1) + u16(0x0112) +
         u16(3) + u32(1) + u16(value) + u16(0) + u32(0);
}

std::string App1(std::string_view payload) {
  const std::size_t length = payload.size() + 2;
  return std::string("\xFF\xE1") + static_cast<char>(length >> 8) +
         static_cast<char>(length & 0xFF) + std::string(payload);
}

std::string WithSegmentAfterSoi(const std::string& jpeg, const std::string& segment) {
  return jpeg.substr(0, 2) + segment + jpeg.substr(2);
}

void ExpectSameAsOpenCvColor(const std::string& bytes, const std::string& what) {
  const auto expected = OpenCvColor(bytes);
  const auto decoded = DecodeColorImage(bytes, what);
  ASSERT_TRUE(expected.has_value()) << what << ": OpenCV cannot decode the test image";
  ASSERT_TRUE(decoded.ok()) << decoded.message();
  ASSERT_EQ(decoded->width, expected->width) << what;
  ASSERT_EQ(decoded->height, expected->height) << what;
  EXPECT_TRUE(decoded->pixels == expected->pixels) << what << ": pixels differ from OpenCV's";
}

// ---- the tests ----

struct PngKind {
  int color_type;
  std::vector<int> depths;
};
const std::vector<PngKind> kPngKinds = {
    {0, {1, 2, 4, 8, 16}}, {2, {8, 16}}, {3, {1, 2, 4, 8}}, {4, {8, 16}}, {6, {8, 16}}};

TEST(ImageDecode, EveryPngKindDecodesAsOpenCvDid) {
  for (const PngKind& kind : kPngKinds) {
    for (const int depth : kind.depths) {
      for (const bool interlaced : {false, true}) {
        for (const bool trns : {false, true}) {
          if (trns && (kind.color_type == 4 || kind.color_type == 6)) continue;
          PngSpec spec = MakePngSpec(kind.color_type, depth, interlaced);
          if (trns)
            spec.trns = kind.color_type == 3   ? std::string("\x10\x80\xff", 3)
                        : kind.color_type == 0 ? std::string("\0\x01", 2)
                                               : std::string("\0\x01\0\x02\0\x03", 6);
          const std::string bytes = EncodePng(spec);
          const std::string what = "type " + std::to_string(kind.color_type) + ", " +
                                   std::to_string(depth) + "-bit" + (interlaced ? ", Adam7" : "") +
                                   (trns ? ", tRNS" : "");
          SCOPED_TRACE(what);
          ExpectSameAsOpenCvColor(bytes, what);
          // IMREAD_UNCHANGED: the same layout, and for one channel the same samples.
          const auto unchanged = OpenCvUnchangedDecode(bytes);
          ASSERT_TRUE(unchanged.has_value());
          const auto layout = ReadPngLayout(bytes, what);
          ASSERT_TRUE(layout.ok()) << layout.message();
          EXPECT_EQ(layout->channels, unchanged->channels);
          EXPECT_EQ(layout->bit_depth, unchanged->bit_depth);
          const auto grey = DecodeGreyPng(bytes, what);
          ASSERT_EQ(grey.ok(), unchanged->channels == 1) << grey.message();
          if (grey.ok()) {
            EXPECT_TRUE(grey->pixels == unchanged->grey.pixels);
          }
        }
      }
    }
  }
}

// Every row filter, alone and mixed, on every PNG kind and on widths of 1, 2 and 5 pixels
// (the first bytes of a row, which have no left neighbour), plain files (the fast path) and
// interlaced ones (libspng): the same pixels as OpenCV; and every cut of a filtered depth map
// and every damaged byte of it behave as in OpenCV.
TEST(ImageDecode, EveryRowFilterDecodesAsOpenCvDid) {
  int compared = 0;
  for (const PngKind& kind : kPngKinds) {
    for (const int depth : kind.depths) {
      for (const int filter : {1, 2, 3, 4, -1, -2}) {
        for (const int width : {1, 2, 5, 37}) {
          for (const bool interlaced : {false, true}) {
            PngSpec spec = MakePngSpec(kind.color_type, depth, interlaced, 11 + width);
            spec.filter = filter;
            if (width != 37) {
              spec.width = width;
              spec.samples.resize(std::size_t(width) * spec.height *
                                  SamplesPerPixel(kind.color_type));
            }
            const std::string bytes = EncodePng(spec);
            const std::string what = "type " + std::to_string(kind.color_type) + ", " +
                                     std::to_string(depth) + "-bit, filter " +
                                     std::to_string(filter) + ", width " + std::to_string(width) +
                                     (interlaced ? ", Adam7" : "");
            SCOPED_TRACE(what);
            ExpectSameAsOpenCvColor(bytes, what);
            const auto unchanged = OpenCvUnchangedDecode(bytes);
            ASSERT_TRUE(unchanged.has_value());
            const auto grey = DecodeGreyPng(bytes, what);
            ASSERT_EQ(grey.ok(), unchanged->channels == 1) << grey.message();
            if (grey.ok()) {
              EXPECT_TRUE(grey->pixels == unchanged->grey.pixels);
            }
            ++compared;
          }
        }
      }
    }
  }
  EXPECT_EQ(compared, 15 * 6 * 4 * 2);  // 15 kinds and depths
  PngSpec depth = MakePngSpec(0, 16, false);
  depth.filter = -1;
  const std::string png = EncodePng(depth);
  for (std::size_t length = 0; length < png.size(); ++length) {
    EXPECT_FALSE(DecodeGreyPng(png.substr(0, length), "cut.png").ok()) << length;
  }
  for (std::size_t at = 8; at < png.size(); ++at) {
    std::string damaged = png;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x24);
    const auto decoded = DecodeGreyPng(damaged, "damaged.png");
    const auto expected = OpenCvUnchangedDecode(damaged);
    ASSERT_EQ(decoded.ok(), expected.has_value() && expected->channels == 1)
        << at << ": " << (decoded.ok() ? "" : decoded.message());
    if (decoded.ok()) {
      EXPECT_TRUE(decoded->pixels == expected->grey.pixels) << at;
    }
  }
}

// `png` with its IHDR declaring `height` rows (the CRC made right).
std::string WithHeight(const std::string& png, int height) {
  std::string ihdr = png.substr(16, 13);
  ihdr.replace(4, 4, BigEndian(height));
  return png.substr(0, 8) + Chunk("IHDR", ihdr) + png.substr(8 + 25);
}

// `png` (its first IDAT holding the zlib header) with the header's first byte `cmf` and FCHECK
// recomputed, the CRC made right.
std::string WithZlibHeader(const std::string& png, unsigned char cmf) {
  const std::size_t idat = png.find("IDAT") - 4;
  const std::uint32_t length = (std::uint32_t(static_cast<unsigned char>(png[idat])) << 24) |
                               (std::uint32_t(static_cast<unsigned char>(png[idat + 1])) << 16) |
                               (std::uint32_t(static_cast<unsigned char>(png[idat + 2])) << 8) |
                               std::uint32_t(static_cast<unsigned char>(png[idat + 3]));
  std::string data = png.substr(idat + 8, length);
  unsigned flg = static_cast<unsigned char>(data[1]) & 0xE0;
  flg += 31 - (cmf * 256u + flg) % 31;
  data[0] = static_cast<char>(cmf);
  data[1] = static_cast<char>(flg);
  return png.substr(0, idat) + Chunk("IDAT", data) + png.substr(idat + 12 + length);
}

// `png` with the byte `back` bytes from the end of its zlib stream (in the last IDAT, an
// Adler-32 byte for back <= 4) changed, the CRC made right.
std::string WithLastStreamByte(const std::string& png, std::size_t back) {
  const std::size_t idat = png.rfind("IDAT") - 4;
  const std::size_t length = png.size() - idat - 12 - 12;  // the IEND chunk follows
  std::string data = png.substr(idat + 8, length);
  data[length - back] = static_cast<char>(data[length - back] ^ 0x10);
  return png.substr(0, idat) + Chunk("IDAT", data) + png.substr(idat + 12 + length);
}

// Plain files the fast path leaves to libspng: a chunk after the image data, bytes after IEND,
// a zlib stream with a small window, extra image data: the same outcome as OpenCV.
TEST(ImageDecode, UnusualPlainFilesDecodeAsOpenCvDid) {
  PngSpec spec = MakePngSpec(0, 16, false);
  spec.filter = -1;
  const std::string png = EncodePng(spec);
  const std::string iend = Chunk("IEND", "");
  const std::string body = png.substr(0, png.size() - iend.size());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"text after the image data", body + Chunk("tEXt", std::string("k\0v", 3)) + iend},
      {"bytes after IEND", png + "trailing"},
      {"an empty IDAT after the data", body + Chunk("IDAT", "") + iend},
      {"an unknown critical chunk after the data", body + Chunk("CRIT", "x") + iend},
      {"an IDAT after another chunk",
       [&] {
         const std::size_t last_idat = body.rfind("IDAT") - 4;
         return body.substr(0, last_idat) + Chunk("tEXt", std::string("k\0v", 3)) +
                body.substr(last_idat) + iend;
       }()},
      {"image data for one row less than the header says", WithHeight(png, spec.height + 1)},
      {"image data for one row more than the header says", WithHeight(png, spec.height - 1)},
      {"a zlib stream with a 256-byte window", WithZlibHeader(png, 0x08)},
      {"a wrong Adler-32 (the CRCs right)", WithLastStreamByte(png, 1)},
      {"a wrong Adler-32 in its first byte", WithLastStreamByte(png, 4)},
  };
  for (const auto& [what, bytes] : cases) {
    SCOPED_TRACE(what);
    const auto decoded = DecodeGreyPng(bytes, what);
    const auto expected = OpenCvUnchangedDecode(bytes);
    ASSERT_EQ(decoded.ok(), expected.has_value()) << (decoded.ok() ? "" : decoded.message());
    if (decoded.ok()) {
      EXPECT_TRUE(decoded->pixels == expected->grey.pixels);
    }
  }
}

TEST(ImageDecode, SixteenBitSamplesKeepTheirValueAndTheColourImageTheirHighByte) {
  PngSpec spec = MakePngSpec(0, 16, false);
  spec.samples[0] = 0x0102;
  spec.samples[1] = 0xFF00;
  spec.samples[2] = 0x00FF;
  const std::string bytes = EncodePng(spec);
  const auto grey = DecodeGreyPng(bytes, "d.png");
  ASSERT_TRUE(grey.ok()) << grey.message();
  EXPECT_EQ(grey->pixels[0], 0x0102);
  EXPECT_EQ(grey->pixels[1], 0xFF00);
  EXPECT_EQ(grey->pixels[2], 0x00FF);
  EXPECT_TRUE(grey->pixels == OpenCvUnchangedDecode(bytes)->grey.pixels);
  const auto color = DecodeColorImage(bytes, "d.png");
  ASSERT_TRUE(color.ok()) << color.message();
  EXPECT_EQ(color->pixels[0], (Rgb8{1, 1, 1}));
  EXPECT_EQ(color->pixels[1], (Rgb8{255, 255, 255}));
  EXPECT_EQ(color->pixels[2], (Rgb8{0, 0, 0}));
}

// A large texture stored in one IDAT chunk of 20 MB (the chunk limits bound ancillary chunks).
TEST(ImageDecode, OneLargeImageDataChunkDecodes) {
  PngSpec spec = MakePngSpec(2, 8, false);
  spec.width = 2600;
  spec.height = 2600;
  spec.samples.assign(std::size_t(spec.width) * spec.height * 3, 0);
  std::uint32_t seed = 9;
  for (std::uint16_t& sample : spec.samples) sample = static_cast<std::uint16_t>(Lcg(seed) & 0xFF);
  spec.one_idat = true;
  spec.zlib_level = 0;
  const std::string bytes = EncodePng(spec);
  ASSERT_GT(bytes.size(), std::size_t{16} << 20);  // above the 16 MiB ancillary chunk limit
  ExpectSameAsOpenCvColor(bytes, "one 20 MB IDAT");
}

TEST(ImageDecode, PaletteIndexPastThePaletteIsBlackAsInOpenCv) {
  PngSpec spec = MakePngSpec(3, 8, false);
  spec.palette_entries = 4;
  for (std::size_t i = 0; i < spec.samples.size(); ++i) spec.samples[i] = i % 9;
  const std::string bytes = EncodePng(spec);
  const auto decoded = DecodeColorImage(bytes, "p.png");
  const auto expected = OpenCvColor(bytes);
  ASSERT_EQ(decoded.ok(), expected.has_value()) << decoded.message();
  if (decoded.ok()) {
    EXPECT_TRUE(decoded->pixels == expected->pixels);
  }
}

TEST(ImageDecode, EveryJpegKindDecodesAsOpenCvDid) {
  for (const auto& [width, height] : std::vector<std::pair<int, int>>{{37, 23}, {96, 54}, {8, 8}}) {
    const ColorImage picture = TestPicture(width, height);
    for (const int subsampling :
         {TJSAMP_444, TJSAMP_422, TJSAMP_420, TJSAMP_440, TJSAMP_411, TJSAMP_GRAY}) {
      for (const int quality : {50, 92, 100}) {
        for (const int flags : {0, TJFLAG_PROGRESSIVE}) {
          const std::string what = std::to_string(width) + "x" + std::to_string(height) +
                                   " subsampling " + std::to_string(subsampling) + " quality " +
                                   std::to_string(quality) + (flags ? " progressive" : "");
          SCOPED_TRACE(what);
          ExpectSameAsOpenCvColor(EncodeJpeg(picture, subsampling, quality, flags), what);
        }
      }
    }
  }
  // OpenCV's own encoder (what the synthetic world writes), with restart markers too.
  cv::Mat bgr(61, 97, CV_8UC3);
  cv::randu(bgr, 0, 255);
  for (const std::vector<int>& params :
       {std::vector<int>{},
        {cv::IMWRITE_JPEG_RST_INTERVAL, 3},
        {cv::IMWRITE_JPEG_PROGRESSIVE, 1, cv::IMWRITE_JPEG_QUALITY, 80}}) {
    std::vector<unsigned char> encoded;
    ASSERT_TRUE(cv::imencode(".jpg", bgr, encoded, params));
    ExpectSameAsOpenCvColor(std::string(encoded.begin(), encoded.end()), "OpenCV-encoded JPEG");
  }
}

TEST(ImageDecode, ExifOrientationIsAppliedAsOpenCvDid) {
  const ColorImage picture = TestPicture(13, 7);
  const std::string jpeg = EncodeJpeg(picture, TJSAMP_444, 100, 0);
  const std::string png = EncodePng(MakePngSpec(2, 8, false));
  for (const bool little_endian : {true, false}) {
    for (int orientation = 0; orientation <= 9; ++orientation) {
      const std::string tiff = OrientationTiff(orientation, little_endian);
      const std::string what = "orientation " + std::to_string(orientation);
      SCOPED_TRACE(what);
      ExpectSameAsOpenCvColor(WithSegmentAfterSoi(jpeg, App1("Exif" + std::string(2, '\0') + tiff)),
                              what + " (JPEG)");
      ExpectSameAsOpenCvColor(png.substr(0, 33) + Chunk("eXIf", tiff) + png.substr(33),
                              what + " (PNG)");
    }
  }
  // Only the first APP1 segment counts (an XMP one first hides the EXIF one), and a directory
  // that runs past its end keeps the entries read before.
  const std::string exif6 = App1("Exif" + std::string(2, '\0') + OrientationTiff(6, true));
  const std::string xmp = App1("http://ns.adobe.com/xap/1.0/\0<x:xmpmeta/>");
  ExpectSameAsOpenCvColor(WithSegmentAfterSoi(jpeg, xmp + exif6), "XMP before EXIF");
  std::string overlong = OrientationTiff(8, true);
  overlong[8] = '\x40';  // 64 entries, only one there
  ExpectSameAsOpenCvColor(WithSegmentAfterSoi(jpeg, App1("Exif" + std::string(2, '\0') + overlong)),
                          "directory past the end");
  std::string string_first = "II*\0\x08\0\0\0\x02\0"s;
  string_first += std::string("\x0f\x01\x02\0\x40\0\0\0\xf0\0\0\0", 12);  // Make, far offset
  string_first += std::string("\x12\x01\x03\0\x01\0\0\0\x06\0\0\0", 12);
  ExpectSameAsOpenCvColor(
      WithSegmentAfterSoi(jpeg, App1("Exif" + std::string(2, '\0') + string_first)),
      "unreadable entry before the orientation");
}

TEST(ImageDecode, TexturesDecodeAsOpenImageIoDid) {
  testing::TempDir dir;
  const ColorImage picture = TestPicture(37, 23);
  std::vector<std::pair<std::string, std::string>> files = {
      {"rgb8.png", EncodePng(MakePngSpec(2, 8, false))},
      {"rgb8_adam7.png", EncodePng(MakePngSpec(2, 8, true))},
      {"grey8.png", EncodePng(MakePngSpec(0, 8, false))},
      {"grey4.png", EncodePng(MakePngSpec(0, 4, false))},
      {"grey1.png", EncodePng(MakePngSpec(0, 1, false))},
      {"palette8.png", EncodePng(MakePngSpec(3, 8, false))},
      {"palette2.png", EncodePng(MakePngSpec(3, 2, false))},
      {"t420.jpg", EncodeJpeg(picture, TJSAMP_420, 92, 0)},
      {"t444.jpg", EncodeJpeg(picture, TJSAMP_444, 75, 0)},
      {"grey.jpg", EncodeJpeg(picture, TJSAMP_GRAY, 90, 0)},
      {"progressive.jpg", EncodeJpeg(picture, TJSAMP_420, 90, TJFLAG_PROGRESSIVE)},
      {"rotated.jpg",
       WithSegmentAfterSoi(EncodeJpeg(picture, TJSAMP_420, 90, 0),
                           App1("Exif" + std::string(2, '\0') + OrientationTiff(6, true)))},
  };
  for (const auto& [name, bytes] : files) {
    SCOPED_TRACE(name);
    testing::WriteTextFile(dir / name, bytes);
    const auto expected = testing::OiioTexture(dir / name);
    ASSERT_TRUE(expected.has_value());
    const auto decoded = DecodeTextureImage(bytes, name);
    ASSERT_TRUE(decoded.ok()) << decoded.message();
    ASSERT_EQ(decoded->width, expected->width);
    ASSERT_EQ(decoded->height, expected->height);
    EXPECT_TRUE(decoded->pixels == expected->pixels) << "pixels differ from OpenImageIO's";
  }
  // What OpenImageIO premultiplied or rescaled is refused, naming the file.
  PngSpec grey_trns = MakePngSpec(0, 8, false);
  grey_trns.trns = std::string("\0\x05", 2);
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::string>>{
           {"rgba.png", EncodePng(MakePngSpec(6, 8, false))},
           {"ga.png", EncodePng(MakePngSpec(4, 8, false))},
           {"rgb16.png", EncodePng(MakePngSpec(2, 16, false))},
           {"grey_trns.png", EncodePng(grey_trns)},
           {"cmyk.jpg", EncodeJpeg(picture, TJSAMP_444, 90, 0, TJPF_CMYK)}}) {
    const auto refused = DecodeTextureImage(bytes, "models/" + name);
    ASSERT_FALSE(refused.ok()) << name;
    EXPECT_NE(refused.message().find("models/" + name + ": a "), std::string::npos)
        << refused.message();
  }
}

TEST(ImageDecode, CmykJpegsAreRefusedWithAMessage) {
  const std::string cmyk = EncodeJpeg(TestPicture(16, 16), TJSAMP_444, 90, 0, TJPF_CMYK);
  ASSERT_FALSE(cmyk.empty());
  const auto refused = DecodeColorImage(cmyk, "frame.color.jpg");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("frame.color.jpg: a CMYK JPEG"), std::string::npos)
      << refused.message();
}

// Every cut of a PNG and a JPEG is an error naming the file (libpng also failed every cut
// PNG, and a cut JPEG is caught by its missing end marker), never a crash; damaged bytes too.
TEST(ImageDecode, TruncatedAndDamagedFilesAreErrorsNamingTheFile) {
  const std::string png = EncodePng(MakePngSpec(0, 16, false));
  const std::string jpeg = EncodeJpeg(TestPicture(37, 23), TJSAMP_420, 90, TJFLAG_PROGRESSIVE);
  for (std::size_t length = 0; length < png.size(); ++length) {
    const auto cut = DecodeGreyPng(png.substr(0, length), "cut.png");
    ASSERT_FALSE(cut.ok()) << length << " of " << png.size() << " bytes; OpenCV "
                           << OpenCvUnchangedDecode(png.substr(0, length)).has_value();
    EXPECT_EQ(cut.message().rfind("cut.png: ", 0), 0u) << cut.message();
    EXPECT_FALSE(OpenCvUnchangedDecode(png.substr(0, length)).has_value()) << length;
  }
  for (std::size_t length = 0; length < jpeg.size(); ++length) {
    const auto cut = DecodeColorImage(jpeg.substr(0, length), "cut.jpg");
    ASSERT_FALSE(cut.ok()) << length;
    EXPECT_EQ(cut.message().rfind("cut.jpg: ", 0), 0u) << cut.message();
  }
  for (std::size_t at = 8; at < png.size(); at += 3) {
    std::string damaged = png;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x5A);
    const auto decoded = DecodeGreyPng(damaged, "damaged.png");
    const auto expected = OpenCvUnchangedDecode(damaged);
    if (!decoded.ok()) {
      EXPECT_EQ(decoded.message().rfind("damaged.png: ", 0), 0u);
    }
    if (decoded.ok() && expected.has_value() && expected->channels == 1) {
      EXPECT_TRUE(decoded->pixels == expected->grey.pixels) << at;
    }
  }
  for (std::size_t at = 2; at < jpeg.size(); at += 5) {
    std::string damaged = jpeg;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x21);
    const auto decoded = DecodeColorImage(damaged, "damaged.jpg");
    if (!decoded.ok()) {
      EXPECT_EQ(decoded.message().rfind("damaged.jpg: ", 0), 0u);
    }
  }
}

// The committed PNG/JPEG fixtures (the fuzz seeds: synthetic-world frames, every PNG kind,
// JPEG forms, cut files): the same success and the same pixels as OpenCV; textures as OIIO.
TEST(ImageDecode, CommittedFixturesDecodeAsBefore) {
  int compared = 0;
  for (const char* folder : {"tests/fuzz/corpus/images", "tests/fuzz/corpus/image_decode"}) {
    for (const auto& entry : std::filesystem::directory_iterator(testing::SourceDir() / folder)) {
      const std::string name = entry.path().string();
      SCOPED_TRACE(name);
      const std::string bytes = testing::ReadTextFile(entry.path());
      ASSERT_TRUE(SniffImageFormat(bytes).has_value());
      const auto color = DecodeColorImage(bytes, name);
      const auto expected_color = OpenCvColor(bytes);
      ASSERT_EQ(color.ok(), expected_color.has_value()) << (color.ok() ? "" : color.message());
      if (color.ok()) {
        EXPECT_TRUE(color->pixels == expected_color->pixels);
      }
      if (SniffImageFormat(bytes) == ImageFormat::kPng) {
        const auto grey = DecodeGreyPng(bytes, name);
        const auto expected = OpenCvUnchangedDecode(bytes);
        ASSERT_EQ(grey.ok(), expected.has_value() && expected->channels == 1)
            << (grey.ok() ? "" : grey.message());
        if (grey.ok()) {
          EXPECT_TRUE(grey->pixels == expected->grey.pixels);
        }
      }
      const auto texture = DecodeTextureImage(bytes, name);
      if (texture.ok()) {
        const auto expected = testing::OiioTexture(entry.path());
        ASSERT_TRUE(expected.has_value());
        EXPECT_TRUE(texture->pixels == expected->pixels);
      }
      ++compared;
    }
  }
  EXPECT_GE(compared, 20);
}

// Damaged or unusual ancillary chunks, which libpng (so OpenCV) dropped with a warning, are
// dropped too: the same pixels.
TEST(ImageDecode, DamagedAncillaryChunksAreDroppedAsInOpenCv) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"text", Chunk("tEXt", std::string("Comment\0made by a test", 23))},
      {"text without keyword", Chunk("tEXt", std::string("\0no keyword", 11))},
      {"ztxt garbage", Chunk("zTXt", std::string("Comment\0\0garbage", 17))},
      {"iccp garbage", Chunk("iCCP", std::string("icc\0\0garbage", 13))},
      {"srgb too long", Chunk("sRGB", std::string("\0\0", 2))},
      {"gama zero", Chunk("gAMA", std::string("\0\0\0\0", 4))},
      {"exif bad order", Chunk("eXIf", "XX*\0\x08\0\0\0")},
      {"exif twice",
       Chunk("eXIf", OrientationTiff(3, true)) + Chunk("eXIf", OrientationTiff(6, true))},
      {"bad crc",
       [] {
         std::string c = Chunk("tEXt", std::string("Comment\0x", 9));
         c.back() = static_cast<char>(c.back() ^ 1);
         return c;
       }()},
      {"private chunk", Chunk("prVt", "data")},
      {"phys", Chunk("pHYs", std::string("\0\0\x0b\x13\0\0\x0b\x13\x01", 9))},
  };
  for (const auto& [what, chunks] : cases) {
    SCOPED_TRACE(what);
    PngSpec spec = MakePngSpec(2, 8, false);
    spec.chunks_before_idat = chunks;
    const std::string bytes = EncodePng(spec);
    ExpectSameAsOpenCvColor(bytes, what);
  }
}

// More than 1,000 ancillary chunks are refused (libpng skipped those past 1,000 with a
// warning); one of 17 MiB is read past as libpng did (it skipped chunks over 8 MB).
TEST(ImageDecode, ChunkFloodsAreRefusedAndLargeChunksSkipped) {
  PngSpec many = MakePngSpec(0, 8, false);
  for (int i = 0; i < 1100; ++i) many.chunks_before_idat += Chunk("tEXt", std::string("k\0v", 3));
  const auto flood = DecodeColorImage(EncodePng(many), "many.png");
  ASSERT_FALSE(flood.ok());
  EXPECT_EQ(flood.message(), "many.png: cannot decode the PNG: reached chunk/cache limits");
  PngSpec big = MakePngSpec(0, 8, false);
  std::string text(std::size_t{17} << 20, 'v');
  text[1] = '\0';  // keyword "v", then 17 MiB of text
  big.chunks_before_idat = Chunk("tEXt", text);
  ExpectSameAsOpenCvColor(EncodePng(big), "a 17 MiB tEXt chunk");
}

// The file: 223 bytes named .rendered.depth.png with a DICOM preamble reached
// OpenCV's DICOM reader and aborted `rio10 eval`; now only the signature is looked at.
TEST(ImageDecode, OnlyPngAndJpegSignaturesAreDecoded) {
  std::string dicom(128, '\0');
  dicom += "DICM";
  dicom += std::string(223 - dicom.size(), '\x02');
  ASSERT_EQ(dicom.size(), 223u);
  const auto depth = DecodeGreyPng(dicom, "frame-000000.rendered.depth.png");
  ASSERT_FALSE(depth.ok());
  EXPECT_EQ(depth.message(),
            "frame-000000.rendered.depth.png: not a PNG file (its first bytes are no such "
            "signature)");
  const auto color = DecodeColorImage(dicom, "frame-000000.color.jpg");
  ASSERT_FALSE(color.ok());
  EXPECT_NE(color.message().find("not a PNG or JPEG file"), std::string::npos);
  const std::string jpeg = EncodeJpeg(TestPicture(8, 8), TJSAMP_420, 90, 0);
  EXPECT_NE(DecodeGreyPng(jpeg, "d.png").message().find("d.png: not a PNG file"),
            std::string::npos);

  // Forged sizes are refused before anything is allocated.
  std::string huge_png =
      "\x89PNG\r\n\x1a\n" + Chunk("IHDR", BigEndian(40000) + BigEndian(40000) + "\x10\0\0\0\0"s);
  EXPECT_NE(DecodeGreyPng(huge_png, "h.png").message().find("40000 x 40000 pixels"),
            std::string::npos);
  std::string huge_jpeg = jpeg;
  const std::size_t sof = huge_jpeg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  huge_jpeg.replace(sof + 5, 4, "\xFD\xE8\xFD\xE8");  // 65000 x 65000
  const auto forged = DecodeColorImage(huge_jpeg, "h.jpg");
  ASSERT_FALSE(forged.ok());
  EXPECT_NE(forged.message().find("h.jpg: JPEG of 65000 x 65000 pixels"), std::string::npos)
      << forged.message();
}

}  // namespace
}  // namespace rio10
