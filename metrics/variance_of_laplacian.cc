#include "metrics/variance_of_laplacian.h"

#include <algorithm>
#include <cmath>

namespace rio10 {
namespace {

// cv::borderInterpolate for BORDER_REFLECT_101 with one pixel of overhang
// (gfedcb|abcdefgh|gfedcba).
int Reflect101(int index, int length) {
  if (length == 1) return 0;
  if (index < 0) return -index;
  if (index >= length) return 2 * length - 2 - index;
  return index;
}

}  // namespace

Image<std::uint8_t> ToGrey8(ImageView<Rgb8> color) {
  Image<std::uint8_t> grey(color.width, color.height);
  constexpr int kR = 9798, kG = 19235, kB = 3735, kShift = 15;
  for (std::size_t k = 0; k < grey.pixels.size(); ++k) {
    const Rgb8 p = color.pixels[k];
    grey.pixels[k] =
        static_cast<std::uint8_t>((p.r * kR + p.g * kG + p.b * kB + (1 << (kShift - 1))) >> kShift);
  }
  return grey;
}

double VarianceOfLaplacian(ImageView<std::uint8_t> grey) {
  const int w = grey.width, h = grey.height;
  if (w <= 0 || h <= 0) return 0.0;
  // The Laplacian of 8-bit values is an integer in [-1020, 1020]: sums are exact in int64 (and
  // OpenCV's double sums of them are exact too), so only the final step below can round.
  std::int64_t sum = 0, sum2 = 0;
  for (int row = 0; row < h; ++row) {
    const int up = Reflect101(row - 1, h), down = Reflect101(row + 1, h);
    for (int col = 0; col < w; ++col) {
      const int left = Reflect101(col - 1, w), right = Reflect101(col + 1, w);
      const int lap = grey.at(col, up) + grey.at(col, down) + grey.at(left, row) +
                      grey.at(right, row) - 4 * grey.at(col, row);
      sum += lap;
      sum2 += static_cast<std::int64_t>(lap) * lap;
    }
  }
  // cv::meanStdDev: scale = 1/n; mean = s*scale; sd = sqrt(max(sq*scale - mean^2, 0)).
  const double scale = 1.0 / (static_cast<double>(w) * h);
  const double mean = static_cast<double>(sum) * scale;
  const double sd = std::sqrt(std::max(static_cast<double>(sum2) * scale - mean * mean, 0.0));
  return sd * sd;
}

double VarianceOfLaplacianOfColor(ImageView<Rgb8> color) {
  return VarianceOfLaplacian(ToGrey8(color));
}

}  // namespace rio10
