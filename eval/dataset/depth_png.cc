#include "eval/dataset/depth_png.h"

#include <libdeflate.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "eval/dataset/dataset.h"
#include "metrics/base/file_io.h"
#include "metrics/base/image_decode.h"

namespace rio10 {
namespace {

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

std::uint32_t BigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

inline int Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Undoes the PNG filter of one row (bpp = 2 bytes a pixel) in place, given the previous
// unfiltered row (nullptr for the first row, i.e. zeros).
bool Unfilter(unsigned char filter, unsigned char* row, const unsigned char* prior,
              std::size_t bytes) {
  constexpr std::size_t bpp = 2;
  switch (filter) {
    case 0:
      return true;
    case 1:
      for (std::size_t i = bpp; i < bytes; ++i)
        row[i] = static_cast<unsigned char>(row[i] + row[i - bpp]);
      return true;
    case 2:
      if (prior) {
        for (std::size_t i = 0; i < bytes; ++i)
          row[i] = static_cast<unsigned char>(row[i] + prior[i]);
      }
      return true;
    case 3:
      for (std::size_t i = 0; i < bytes; ++i) {
        const int left = i >= bpp ? row[i - bpp] : 0;
        const int up = prior ? prior[i] : 0;
        row[i] = static_cast<unsigned char>(row[i] + ((left + up) >> 1));
      }
      return true;
    case 4:
      for (std::size_t i = 0; i < bytes; ++i) {
        const int left = i >= bpp ? row[i - bpp] : 0;
        const int up = prior ? prior[i] : 0;
        const int up_left = (i >= bpp && prior) ? prior[i - bpp] : 0;
        row[i] = static_cast<unsigned char>(row[i] + Paeth(left, up, up_left));
      }
      return true;
    default:
      return false;
  }
}

thread_local std::string file_bytes;
thread_local std::vector<unsigned char> zlib_stream;
thread_local std::vector<unsigned char> raw;
thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> decompressor;

}  // namespace

Status ReadDepthPngFast(const std::filesystem::path& path, DepthImage* depth_mm) {
  const std::string name = path.string();
  if (Status read = ReadFileInto(path, file_bytes); !read.ok()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return Error{name + ": file not found"};
    return read;
  }
  const auto fallback = [&]() -> Status {
    auto depth = ReadDepthPng(path);
    if (!depth) return depth.error();
    *depth_mm = std::move(*depth);
    return OkStatus();
  };
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto* p = reinterpret_cast<const unsigned char*>(file_bytes.data());
  const std::size_t size = file_bytes.size();
  if (size < 8 + 25 || std::memcmp(p, kSignature, 8) != 0) return fallback();
  std::size_t pos = 8;
  std::uint32_t width = 0, height = 0;
  bool header = false;
  zlib_stream.clear();
  while (pos + 12 <= size) {
    const std::uint32_t length = BigEndian32(p + pos);
    const unsigned char* type = p + pos + 4;
    if (length > size - pos - 12) return Error{name + ": truncated PNG (chunk runs past the end)"};
    const unsigned char* data = p + pos + 8;
    if (std::memcmp(type, "IHDR", 4) == 0) {
      if (length != 13) return fallback();
      width = BigEndian32(data);
      height = BigEndian32(data + 4);
      // 16-bit, greyscale, deflate, standard filters, no interlace: the depth-map form.
      if (data[8] != 16 || data[9] != 0 || data[10] != 0 || data[11] != 0 || data[12] != 0) {
        return fallback();
      }
      header = true;
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      zlib_stream.insert(zlib_stream.end(), data, data + length);
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      break;
    }
    pos += 12 + length;
  }
  if (!header || width == 0 || height == 0) return fallback();
  if (std::uint64_t{width} * height > kMaxImagePixels) {
    return Error{name + ": PNG of " + std::to_string(width) + " x " + std::to_string(height) +
                 " pixels, more than any RIO10 image"};
  }
  if (zlib_stream.empty()) return Error{name + ": PNG without image data (truncated?)"};
  const std::size_t row_bytes = std::size_t{width} * 2;
  raw.resize((row_bytes + 1) * height);
  if (!decompressor) decompressor.reset(libdeflate_alloc_decompressor());
  std::size_t produced = 0;
  const auto result =
      libdeflate_zlib_decompress(decompressor.get(), zlib_stream.data(), zlib_stream.size(),
                                 raw.data(), raw.size(), &produced);
  if (result != LIBDEFLATE_SUCCESS || produced != raw.size()) {
    return Error{name + ": cannot decode the image (truncated or damaged PNG data)"};
  }
  depth_mm->width = static_cast<int>(width);
  depth_mm->height = static_cast<int>(height);
  depth_mm->pixels.resize(std::size_t{width} * height);
  const unsigned char* prior = nullptr;
  for (std::uint32_t row = 0; row < height; ++row) {
    unsigned char* line = raw.data() + row * (row_bytes + 1);
    if (!Unfilter(line[0], line + 1, prior, row_bytes)) {
      return Error{name + ": damaged PNG (unknown row filter " + std::to_string(line[0]) + ")"};
    }
    std::uint16_t* out = depth_mm->pixels.data() + std::size_t{row} * width;
    const unsigned char* in = line + 1;
    for (std::uint32_t col = 0; col < width; ++col) {
      out[col] = static_cast<std::uint16_t>((in[2 * col] << 8) | in[2 * col + 1]);
    }
    prior = line + 1;
  }
  return OkStatus();
}

}  // namespace rio10
