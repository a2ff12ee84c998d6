#include "render/image_writers.h"

#include <spng.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <system_error>
#include <thread>
#include <vector>

namespace rio10 {
namespace {

std::string LowerExtension(std::string_view extension) {
  std::string ext(extension);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!ext.empty() && ext[0] != '.') ext.insert(ext.begin(), '.');
  return ext;
}

Expected<std::string> EncodeSpng16(const Image<std::uint16_t>& image, int level) {
  std::unique_ptr<spng_ctx, decltype(&spng_ctx_free)> ctx(spng_ctx_new(SPNG_CTX_ENCODER),
                                                          &spng_ctx_free);
  if (!ctx) return Error{"libspng: cannot create an encoder"};
  spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1);
  spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_LEVEL, level);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(image.width);
  ihdr.height = static_cast<std::uint32_t>(image.height);
  ihdr.bit_depth = 16;
  ihdr.color_type = SPNG_COLOR_TYPE_GRAYSCALE;
  spng_set_ihdr(ctx.get(), &ihdr);
  // libspng takes 16-bit samples in host byte order and swaps them itself.
  int err = spng_encode_image(ctx.get(), image.pixels.data(), image.pixels.size() * 2, SPNG_FMT_PNG,
                              SPNG_ENCODE_FINALIZE);
  if (err != 0) return Error{std::string("libspng: ") + spng_strerror(err)};
  std::size_t len = 0;
  void* buffer = spng_get_png_buffer(ctx.get(), &len, &err);
  if (buffer == nullptr || err != 0) return Error{std::string("libspng: ") + spng_strerror(err)};
  std::string bytes(static_cast<const char*>(buffer), len);
  std::free(buffer);
  return bytes;
}

Expected<std::string> EncodeOpenCv16(const Image<std::uint16_t>& image, int level) {
  const cv::Mat mat(image.height, image.width, CV_16UC1,
                    const_cast<std::uint16_t*>(image.pixels.data()));
  std::vector<uchar> buffer;
  if (!cv::imencode(".png", mat, buffer, {cv::IMWRITE_PNG_COMPRESSION, level})) {
    return Error{"OpenCV: cannot encode a 16-bit PNG"};
  }
  return std::string(buffer.begin(), buffer.end());
}

Expected<std::string> EncodeOiio16(const Image<std::uint16_t>& image) {
  std::vector<unsigned char> buffer;
  OIIO::Filesystem::IOVecOutput proxy(buffer);
  auto out = OIIO::ImageOutput::create("png");
  if (!out) return Error{"OpenImageIO: no PNG writer"};
  OIIO::ImageSpec spec(image.width, image.height, 1, OIIO::TypeDesc::UINT16);
  if (!out->set_ioproxy(&proxy)) return Error{"OpenImageIO: PNG writer without ioproxy"};
  if (!out->open("memory.png", spec) ||
      !out->write_image(OIIO::TypeDesc::UINT16, image.pixels.data()) || !out->close()) {
    return Error{"OpenImageIO: " + out->geterror()};
  }
  return std::string(buffer.begin(), buffer.end());
}

}  // namespace

Expected<std::string> EncodePng16(const Image<std::uint16_t>& image, PngEncoder encoder,
                                  int level) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    return Error{"cannot encode an empty or inconsistent image as PNG"};
  }
  switch (encoder) {
    case PngEncoder::kSpng:
      return EncodeSpng16(image, level);
    case PngEncoder::kOpenCv:
      return EncodeOpenCv16(image, level);
    case PngEncoder::kOiio:
      return EncodeOiio16(image);
  }
  return Error{"unknown PNG encoder"};
}

Expected<std::string> EncodeColor(const ColorImage& image, std::string_view extension,
                                  int jpeg_quality) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height) {
    return Error{"cannot encode an empty or inconsistent colour image"};
  }
  const std::string ext = LowerExtension(extension);
  std::vector<int> params;
  if (ext == ".png") {
    params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  } else if (ext == ".jpg" || ext == ".jpeg") {
    params = {cv::IMWRITE_JPEG_QUALITY, std::clamp(jpeg_quality, 0, 100)};
  } else {
    return Error{"colour images are written as .png or .jpg, not '" + ext + "'"};
  }
  cv::Mat bgr(image.height, image.width, CV_8UC3);
  for (int row = 0; row < image.height; ++row) {
    auto* out = bgr.ptr<cv::Vec3b>(row);
    for (int col = 0; col < image.width; ++col) {
      const Rgb8& c = image.at(col, row);
      out[col] = cv::Vec3b(c.b, c.g, c.r);
    }
  }
  std::vector<uchar> buffer;
  if (!cv::imencode(ext, bgr, buffer, params)) return Error{"OpenCV: cannot encode " + ext};
  return std::string(buffer.begin(), buffer.end());
}

Status WriteBytesReplacing(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) {
    return Error{path.parent_path().string() + ": cannot create the folder: " + ec.message()};
  }
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path tmp =
      path.string() + ".tmp" +
      std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()) % 100000) + "_" +
      std::to_string(counter.fetch_add(1));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Error{tmp.string() + ": cannot open for writing"};
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return Error{path.string() + ": write failed (disk full?)"};
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return Error{path.string() + ": cannot rename the temporary file into place: " + ec.message()};
  }
  return OkStatus();
}

Status WritePng16(const std::filesystem::path& path, const Image<std::uint16_t>& image) {
  Expected<std::string> bytes = EncodePng16(image);
  if (!bytes.ok()) return Error{path.string() + ": " + bytes.message()};
  return WriteBytesReplacing(path, *bytes);
}

Status WriteColorImage(const std::filesystem::path& path, const ColorImage& image,
                       int jpeg_quality) {
  Expected<std::string> bytes = EncodeColor(image, path.extension().string(), jpeg_quality);
  if (!bytes.ok()) return Error{path.string() + ": " + bytes.message()};
  return WriteBytesReplacing(path, *bytes);
}

}  // namespace rio10
