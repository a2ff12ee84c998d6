#include "render/image_writers.h"

#include <png.h>
#include <turbojpeg.h>
#include <zlib.h>
#include <cctype>

#include <algorithm>
#include <vector>

#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

std::string LowerExtension(std::string_view extension) {
  std::string ext(extension);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!ext.empty() && ext[0] != '.') ext.insert(ext.begin(), '.');
  return ext;
}

// cv::imencode(".png", ..., {IMWRITE_PNG_COMPRESSION, level}) made exactly these libpng calls
// (the same system libpng), so the bytes are the ones OpenCV wrote: zlib `level`, the default
// strategy, libpng's own filter choice, no chunk besides IHDR, IDAT and IEND.
Expected<std::string> EncodeLibpng(const void* pixels, int width, int height, int bit_depth,
                                   int color_type, int channels, int level) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) return Error{"libpng: cannot start the PNG encoder"};
  png_infop info = png_create_info_struct(png);
  std::string out;
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  const std::size_t row_bytes = std::size_t(width) * channels * (bit_depth / 8);
  volatile bool done = false;  // survives libpng's longjmp
  if (info != nullptr && setjmp(png_jmpbuf(png)) == 0) {
    png_set_write_fn(
        png, &out,
        [](png_structp p, png_bytep data, png_size_t size) {
          static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), size);
        },
        [](png_structp) {});
    png_set_compression_level(png, std::clamp(level, 0, 9));
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
    png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (bit_depth == 16) png_set_swap(png);  // host (little-endian) samples to PNG's big-endian
    for (int row = 0; row < height; ++row) {
      rows[row] = const_cast<png_bytep>(static_cast<const png_byte*>(pixels)) + row * row_bytes;
    }
    png_write_image(png, rows.data());
    png_write_end(png, info);
    done = true;
  }
  png_destroy_write_struct(&png, &info);
  if (!done) return Error{"libpng: cannot encode the PNG"};
  return out;
}

// cv::imencode(".jpg", ..., {IMWRITE_JPEG_QUALITY, q}): libjpeg defaults (4:2:0, ISLOW DCT,
// Huffman tables not optimised, JFIF header) at quality q; TurboJPEG picks the fast DCT below
// quality 96 unless told, hence ACCURATEDCT.
Expected<std::string> EncodeTurboJpeg(const ColorImage& image, int quality) {
  tjhandle handle = tjInitCompress();
  if (handle == nullptr) return Error{"TurboJPEG: cannot start the JPEG encoder"};
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  const int result = tjCompress2(
      handle, reinterpret_cast<const unsigned char*>(image.pixels.data()), image.width, 0,
      image.height, TJPF_RGB, &buffer, &size, TJSAMP_420, quality, TJFLAG_ACCURATEDCT);
  Expected<std::string> out =
      result == 0 ? Expected<std::string>(std::string(reinterpret_cast<char*>(buffer), size))
                  : Expected<std::string>(
                        Error{std::string("TurboJPEG: cannot encode: ") + tjGetErrorStr2(handle)});
  tjFree(buffer);
  tjDestroy(handle);
  return out;
}

}  // namespace

Expected<std::string> EncodePng16(const Image<std::uint16_t>& image, int level) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    return Error{"cannot encode an empty or inconsistent image as PNG"};
  }
  return EncodeLibpng(image.pixels.data(), image.width, image.height, 16, PNG_COLOR_TYPE_GRAY, 1,
                      level);
}

Expected<std::string> EncodeColor(const ColorImage& image, std::string_view extension,
                                  int jpeg_quality) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    return Error{"cannot encode an empty or inconsistent colour image"};
  }
  static_assert(sizeof(Rgb8) == 3, "Rgb8 rows are encoded as packed RGB bytes");
  const std::string ext = LowerExtension(extension);
  if (ext == ".png") {
    return EncodeLibpng(image.pixels.data(), image.width, image.height, 8, PNG_COLOR_TYPE_RGB, 3,
                        1);
  }
  if (ext == ".jpg" || ext == ".jpeg")
    return EncodeTurboJpeg(image, std::clamp(jpeg_quality, 0, 100));
  return Error{"colour images are written as .png or .jpg, not '" + ext + "'"};
}

Status WritePng16(const std::filesystem::path& path, const Image<std::uint16_t>& image) {
  Expected<std::string> bytes = EncodePng16(image);
  if (!bytes.ok()) return Error{path.string() + ": " + bytes.message()};
  return WriteFileAtomically(path, *bytes);
}

Status WriteColorImage(const std::filesystem::path& path, const ColorImage& image,
                       int jpeg_quality) {
  Expected<std::string> bytes = EncodeColor(image, path.extension().string(), jpeg_quality);
  if (!bytes.ok()) return Error{path.string() + ": " + bytes.message()};
  return WriteFileAtomically(path, *bytes);
}

}  // namespace rio10
