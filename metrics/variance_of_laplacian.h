// VoL of stats.txt (docs/METRICS.md): the variance of the Laplacian of the frame's real colour
// image converted to grey, a measure of motion blur and texture. Reproduces OpenCV's pipeline
//   cvtColor(COLOR_BGR2GRAY) on 8-bit -> Laplacian(CV_64F, ksize=1) -> meanStdDev, sigma^2
// bit for bit, without OpenCV types in metrics/ (the tests compare against OpenCV itself).
#pragma once

#include <cstdint>

#include "metrics/base/image.h"

namespace rio10 {

// OpenCV 4's 8-bit RGB -> grey: (9798 R + 19235 G + 3735 B + 2^14) >> 15 (fixed point,
// rounded; 0.299, 0.587, 0.114 scaled by 2^15). Verified equal to cv::cvtColor(COLOR_BGR2GRAY)
// on all 2^24 colours with OpenCV 4.6 (the older 2^14 table differs on 43,864 of them).
Image<std::uint8_t> ToGrey8(ImageView<Rgb8> color);

// Variance (population, as meanStdDev) of the 4-neighbour Laplacian 0 1 0 / 1 -4 1 / 0 1 0 of
// a grey image, borders mirrored without repeating the edge (BORDER_REFLECT_101). 0 for an
// empty image.
double VarianceOfLaplacian(ImageView<std::uint8_t> grey);

// ToGrey8 then VarianceOfLaplacian: the VoL column.
double VarianceOfLaplacianOfColor(ImageView<Rgb8> color);

namespace variance_of_laplacian_internal {
// Tests only: cap the SIMD width (0: scalar grey and SSE2 Laplacian, 1 or more: AVX2 where the
// CPU has it, -1 = detect).
void LimitSimdForTesting(int level);
}  // namespace variance_of_laplacian_internal

}  // namespace rio10
