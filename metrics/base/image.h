// Plain row-major images shared by every layer (render writes them, eval reads them from disk,
// metrics consumes them), so that no layer below eval needs OpenCV types.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace rio10 {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

// Owning image of width x height pixels, row-major: pixel (col, row) is pixels[row * width + col].
template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> pixels;

  Image() = default;
  Image(int width_px, int height_px, T fill = T{})
      : width(width_px),
        height(height_px),
        pixels(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px), fill) {}

  T& at(int col, int row) { return pixels[static_cast<std::size_t>(row) * width + col]; }
  const T& at(int col, int row) const {
    return pixels[static_cast<std::size_t>(row) * width + col];
  }
  bool empty() const { return pixels.empty(); }
};

// Non-owning view of the same layout; what the metrics take.
template <typename T>
struct ImageView {
  int width = 0;
  int height = 0;
  std::span<const T> pixels;

  ImageView() = default;
  ImageView(int width_px, int height_px, std::span<const T> data)
      : width(width_px), height(height_px), pixels(data) {}
  ImageView(const Image<T>& image)  // NOLINT: implicit on purpose, a view of an owned image
      : width(image.width), height(image.height), pixels(image.pixels) {}

  const T& at(int col, int row) const {
    return pixels[static_cast<std::size_t>(row) * width + col];
  }
};

// Depth in millimetres, 0 = no surface (docs/FORMATS.md#dataset-layout).
using DepthImage = Image<std::uint16_t>;
using DepthView = ImageView<std::uint16_t>;
// Instance id per pixel, 0 = none.
using InstanceImage = Image<std::uint16_t>;
using ColorImage = Image<Rgb8>;

}  // namespace rio10
