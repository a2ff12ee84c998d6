#include "metrics/base/png_plain_decode.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace rio10 {
namespace {

// The PNG specification's Paeth predictor (section 9.4), the reference.
int SpecPaeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  if (pb <= pc) return b;
  return c;
}

// The specification's predictor of `filter` for byte i of `line` (unfiltered), `prior` above.
int SpecPredictor(int filter, const std::vector<unsigned char>& line,
                  const std::vector<unsigned char>& prior, std::size_t i, std::size_t bpp) {
  const int a = i >= bpp ? line[i - bpp] : 0, b = prior[i], c = i >= bpp ? prior[i - bpp] : 0;
  switch (filter) {
    case 1:
      return a;
    case 2:
      return b;
    case 3:
      return (a + b) / 2;
    case 4:
      return SpecPaeth(a, b, c);
    default:
      return 0;
  }
}

std::vector<unsigned char> SpecFilter(int filter, const std::vector<unsigned char>& line,
                                      const std::vector<unsigned char>& prior, std::size_t bpp) {
  std::vector<unsigned char> out(line.size());
  for (std::size_t i = 0; i < line.size(); ++i) {
    out[i] = static_cast<unsigned char>(line[i] - SpecPredictor(filter, line, prior, i, bpp));
  }
  return out;
}

std::uint32_t Lcg(std::uint32_t& state) {
  state = state * 1664525u + 1013904223u;
  return state >> 8;
}

// Smooth ramps, noise and jumps: every branch of every predictor gets used.
std::vector<unsigned char> TestRow(std::size_t bytes, std::uint32_t& seed) {
  std::vector<unsigned char> row(bytes);
  for (std::size_t i = 0; i < bytes; ++i) {
    const std::uint32_t r = Lcg(seed);
    row[i] = static_cast<unsigned char>(r % 7 == 0 ? r >> 8 : i * 3 + (r & 7));
  }
  return row;
}

TEST(PngPlainDecode, PaethPredictorEqualsTheSpecOnEveryByteTriple) {
  int differing = 0;
  for (int a = 0; a < 256; ++a)
    for (int b = 0; b < 256; ++b)
      for (int c = 0; c < 256; ++c)
        if (PaethPredictor(a, b, c) != SpecPaeth(a, b, c) && ++differing <= 5) {
          ADD_FAILURE() << "a " << a << " b " << b << " c " << c << ": " << PaethPredictor(a, b, c)
                        << " vs " << SpecPaeth(a, b, c);
        }
  EXPECT_EQ(differing, 0);
}

// Paeth rows on every (a, b, c): rows of two 8-byte pixels, the first pixel making the left
// bytes a (its predictor is the upper byte c), the second predicting from a, b and c with
// nothing added, so it holds the predictors of 8 triples.
TEST(PngPlainDecode, PaethRowsEqualTheSpecOnEveryByteTriple) {
  int differing = 0;
  std::vector<unsigned char> row(16), prior(16);
  for (int a = 0; a < 256; ++a) {
    for (int b = 0; b < 256; ++b) {
      for (int c0 = 0; c0 < 256; c0 += 8) {
        for (int j = 0; j < 8; ++j) {
          const int c = c0 + j;
          prior[j] = static_cast<unsigned char>(c);
          prior[8 + j] = static_cast<unsigned char>(b);
          row[j] = static_cast<unsigned char>(a - c);
          row[8 + j] = 0;
        }
        ASSERT_TRUE(UnfilterPngRow(4, row.data(), prior.data(), 16, 8));
        for (int j = 0; j < 8; ++j) {
          if (row[8 + j] != SpecPaeth(a, b, c0 + j) && ++differing <= 5) {
            ADD_FAILURE() << "a " << a << " b " << b << " c " << c0 + j << ": " << int(row[8 + j]);
          }
        }
      }
    }
  }
  EXPECT_EQ(differing, 0);
}

// Every filter on every pixel size, rows of 1 to 1000 pixels: what the specification's filter
// undoes to.
TEST(PngPlainDecode, EveryRowFilterUndoesTheSpecFilterOnEveryPixelSize) {
  std::uint32_t seed = 5;
  int rows = 0;
  for (const std::size_t bpp : {1, 2, 3, 4, 6, 8}) {
    for (const std::size_t pixels : {1, 2, 3, 5, 8, 17, 63, 64, 65, 200, 1000}) {
      const std::size_t bytes = pixels * bpp;
      const std::vector<unsigned char> prior = TestRow(bytes, seed);
      const std::vector<unsigned char> line = TestRow(bytes, seed);
      for (int filter = 0; filter <= 4; ++filter) {
        std::vector<unsigned char> row = SpecFilter(filter, line, prior, bpp);
        ASSERT_TRUE(UnfilterPngRow(filter, row.data(), prior.data(), bytes, bpp));
        EXPECT_EQ(row, line) << "filter " << filter << ", " << bpp << " bytes a pixel, " << pixels
                             << " pixels";
        ++rows;
      }
    }
  }
  EXPECT_EQ(rows, 6 * 11 * 5);
  std::vector<unsigned char> row(6), prior(6);
  EXPECT_FALSE(UnfilterPngRow(5, row.data(), prior.data(), 6, 2));  // no filter 5
  EXPECT_FALSE(UnfilterPngRow(1, row.data(), prior.data(), 6, 5));  // no 5-byte pixels
}

// ---- whole files: a 16-bit grey or 8-bit RGB PNG written here (zlib, chunks by hand) ----

std::string BigEndian(std::uint32_t value) {
  return {static_cast<char>(value >> 24), static_cast<char>(value >> 16),
          static_cast<char>(value >> 8), static_cast<char>(value)};
}

std::string Chunk(std::string_view type, std::string_view data) {
  const std::string body = std::string(type) + std::string(data);
  const auto crc = crc32(0, reinterpret_cast<const Bytef*>(body.data()), body.size());
  return BigEndian(static_cast<std::uint32_t>(data.size())) + body +
         BigEndian(static_cast<std::uint32_t>(crc));
}

struct TestPng {
  PlainPngHeader header;
  std::vector<unsigned char> decoded;  // as DecodePlainPng gives it: host-order 16-bit samples
  std::string file;
};

// `height` rows of `width` pixels, row r filtered with filter r % 5, the zlib stream cut into
// `idat_count` IDAT chunks (an empty IDAT among them when asked).
TestPng MakeTestPng(int bit_depth, int samples, std::size_t width, std::size_t height,
                    int idat_count, bool empty_idat = false) {
  TestPng png;
  png.header = {width, height, bit_depth, samples, false};
  const std::size_t bpp = std::size_t(samples) * bit_depth / 8, row_bytes = width * bpp;
  std::uint32_t seed = 9;
  std::vector<unsigned char> prior(row_bytes, 0);
  std::string raw;
  for (std::size_t r = 0; r < height; ++r) {
    const std::vector<unsigned char> line = TestRow(row_bytes, seed);  // big-endian samples
    const int filter = static_cast<int>(r % 5);
    raw += static_cast<char>(filter);
    const std::vector<unsigned char> filtered = SpecFilter(filter, line, prior, bpp);
    raw.append(filtered.begin(), filtered.end());
    for (std::size_t i = 0; i < row_bytes; ++i) {
      png.decoded.push_back(bit_depth == 16 ? line[i ^ 1] : line[i]);
    }
    prior = line;
  }
  uLongf size = compressBound(raw.size());
  std::string z(size, '\0');
  compress2(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
            raw.size(), 6);
  z.resize(size);
  std::string ihdr =
      BigEndian(static_cast<std::uint32_t>(width)) + BigEndian(static_cast<std::uint32_t>(height));
  ihdr += {static_cast<char>(bit_depth), static_cast<char>(samples == 3 ? 2 : 0), 0, 0, 0};
  png.file = "\x89PNG\r\n\x1a\n" + Chunk("IHDR", ihdr);
  for (int i = 0; i < idat_count; ++i) {
    const std::size_t from = z.size() * i / idat_count, to = z.size() * (i + 1) / idat_count;
    png.file += Chunk("IDAT", z.substr(from, to - from));
    if (empty_idat && i == 0) png.file += Chunk("IDAT", "");
  }
  png.file += Chunk("IEND", "");
  return png;
}

bool Decodes(const TestPng& png, const std::string& file, std::vector<unsigned char>* out) {
  out->assign(png.decoded.size(), 0);
  return DecodePlainPng(file, png.header, out->data(), out->size());
}

TEST(PngPlainDecode, OneOrSeveralImageDataChunksDecodeEveryFilter) {
  std::vector<unsigned char> out;
  for (const int idat_count : {1, 2, 7}) {
    for (const bool empty_idat : {false, true}) {
      const TestPng grey = MakeTestPng(16, 1, 61, 40, idat_count, empty_idat);
      ASSERT_TRUE(Decodes(grey, grey.file, &out)) << idat_count << " IDATs";
      EXPECT_EQ(out, grey.decoded) << idat_count << " IDATs";
      const TestPng rgb = MakeTestPng(8, 3, 37, 25, idat_count, empty_idat);
      ASSERT_TRUE(Decodes(rgb, rgb.file, &out)) << idat_count << " IDATs";
      EXPECT_EQ(out, rgb.decoded) << idat_count << " IDATs";
    }
  }
  // Twice in a row on one thread (the reused buffers), then a smaller image.
  const TestPng large = MakeTestPng(16, 1, 540, 96, 5), small = MakeTestPng(16, 1, 3, 2, 3);
  for (const TestPng* png : {&large, &large, &small}) {
    ASSERT_TRUE(Decodes(*png, png->file, &out));
    EXPECT_EQ(out, png->decoded);
  }
}

// `file` with byte `at` of the zlib stream (counted over the IDATs' data) changed and, when
// `fix_crc`, the CRC of its chunk made right again.
std::string WithStreamByteFlipped(const std::string& file, std::size_t at, bool fix_crc) {
  std::size_t pos = 8;
  while (pos + 12 <= file.size()) {
    const std::uint32_t length = (std::uint32_t(static_cast<unsigned char>(file[pos])) << 24) |
                                 (std::uint32_t(static_cast<unsigned char>(file[pos + 1])) << 16) |
                                 (std::uint32_t(static_cast<unsigned char>(file[pos + 2])) << 8) |
                                 std::uint32_t(static_cast<unsigned char>(file[pos + 3]));
    if (file.compare(pos + 4, 4, "IDAT") == 0) {
      if (at < length) {
        std::string data = file.substr(pos + 8, length);
        data[at] = static_cast<char>(data[at] ^ 0x24);
        std::string chunk = Chunk("IDAT", data);
        if (!fix_crc) chunk.replace(chunk.size() - 4, 4, file.substr(pos + 8 + length, 4));
        return file.substr(0, pos) + chunk + file.substr(pos + 12 + length);
      }
      at -= length;
    }
    pos += 12 + length;
  }
  return file;
}

// A flipped byte anywhere in the compressed data, with the chunk's CRC right or not, and every
// cut of the file: never "decoded" (libspng then decides), never a crash.
TEST(PngPlainDecode, DamagedOrCutFilesAreNotDecoded) {
  std::vector<unsigned char> out;
  for (const int idat_count : {1, 3}) {
    const TestPng png = MakeTestPng(16, 1, 23, 17, idat_count);
    std::size_t stream_bytes = 0, decoded = 0;
    for (std::size_t at = 0;; ++at) {
      const std::string damaged = WithStreamByteFlipped(png.file, at, true);
      if (damaged == png.file) break;
      stream_bytes = at + 1;
      // A changed stream inflates to other bytes (the Adler-32 then differs) or fails; only
      // unused padding bits after the last block may change and still give the same image.
      if (Decodes(png, damaged, &out)) {
        ++decoded;
        EXPECT_EQ(out, png.decoded) << idat_count << " IDATs, stream byte " << at;
      }
      EXPECT_FALSE(Decodes(png, WithStreamByteFlipped(png.file, at, false), &out)) << at;
    }
    EXPECT_GT(stream_bytes, 100u);
    EXPECT_LE(decoded, 1u) << idat_count << " IDATs";
    for (std::size_t length = 0; length < png.file.size(); ++length) {
      EXPECT_FALSE(Decodes(png, png.file.substr(0, length), &out)) << length;
    }
    // Intact data under a wrong CRC (of the first IDAT, of IEND): libspng's call too.
    for (const std::size_t crc_at : {png.file.find("IDAT") - 4, png.file.size() - 12}) {
      std::string wrong_crc = png.file;
      const std::size_t length =
          (std::size_t(static_cast<unsigned char>(wrong_crc[crc_at + 2])) << 8) |
          static_cast<unsigned char>(wrong_crc[crc_at + 3]);
      wrong_crc[crc_at + 8 + length] = static_cast<char>(wrong_crc[crc_at + 8 + length] ^ 1);
      EXPECT_FALSE(Decodes(png, wrong_crc, &out)) << "CRC of the chunk at " << crc_at;
    }
    ASSERT_TRUE(Decodes(png, png.file, &out));
    EXPECT_EQ(out, png.decoded);
  }
}

}  // namespace
}  // namespace rio10
