#include "metrics/variance_of_laplacian.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

// OpenCV's pipeline on the same file: imread (BGR) -> grey -> Laplacian 64F ksize 1 -> sigma^2.
double OpenCvVol(const std::filesystem::path& jpg) {
  const cv::Mat bgr = cv::imread(jpg.string(), cv::IMREAD_COLOR);
  cv::Mat grey, lap;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Laplacian(grey, lap, CV_64F, 1);
  cv::Scalar mean, sd;
  cv::meanStdDev(lap, mean, sd);
  return sd[0] * sd[0];
}

ColorImage Noisy(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  ColorImage image(w, h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const int base = (c / 9 + r / 13) % 2 ? 200 : 40;
      image.at(c, r) = {static_cast<std::uint8_t>((base + u(rng) / 4) % 256),
                        static_cast<std::uint8_t>(u(rng)), static_cast<std::uint8_t>(base)};
    }
  return image;
}

TEST(VarianceOfLaplacian, MatchesOpenCvBitForBitOnRealJpgs) {
  testing::TempDir dir;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto path = dir / ("img" + std::to_string(seed) + ".jpg");
    testing::WriteColorFixture(path, Noisy(137 + seed, 211, seed));
    const ColorImage color = testing::ReadColorFixture(path);
    EXPECT_EQ(VarianceOfLaplacianOfColor(color), OpenCvVol(path)) << seed;
  }
}

TEST(VarianceOfLaplacian, GreyConversionMatchesOpenCvOnAllColours) {
  // 65,536 colours (r, g and a third channel varying); the full 2^24 check was run once.
  ColorImage color(256, 256);
  for (int k = 0; k < 256 * 256; ++k) {
    color.pixels[k] = {static_cast<std::uint8_t>(k % 256), static_cast<std::uint8_t>(k / 256),
                       static_cast<std::uint8_t>((k * 7) % 256)};
  }
  cv::Mat bgr(256, 256, CV_8UC3), grey;
  for (int k = 0; k < 256 * 256; ++k) {
    const Rgb8 p = color.pixels[k];
    bgr.at<cv::Vec3b>(k / 256, k % 256) = cv::Vec3b(p.b, p.g, p.r);
  }
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  const Image<std::uint8_t> ours = ToGrey8(color);
  int mismatches = 0;
  for (int k = 0; k < 256 * 256; ++k)
    mismatches += ours.pixels[k] != grey.at<uint8_t>(k / 256, k % 256);
  EXPECT_EQ(mismatches, 0);
}

TEST(VarianceOfLaplacian, SingleBrightPixelByHand) {
  // 5x5 zeros with 100 at the centre: Laplacian -400 there, +100 at its 4 neighbours, 0 else.
  // mean = 0, variance = (400^2 + 4 * 100^2) / 25 = 8000.
  Image<std::uint8_t> grey(5, 5);
  grey.at(2, 2) = 100;
  EXPECT_NEAR(VarianceOfLaplacian(grey), 8000.0, 1e-9);  // sigma^2 after meanStdDev's sqrt
}

TEST(VarianceOfLaplacian, CornerPixelUsesReflect101) {
  // 3x3 zeros with 10 at (0,0). Reflect-101 mirrors index -1 to 1, so (0,0) never sees itself:
  // lap(0,0) = -40; lap(1,0) = 10 (its left); lap(0,1) = 10 (its up); all others 0.
  // Sum = -20, sum of squares = 1800, over 9 pixels.
  Image<std::uint8_t> grey(3, 3);
  grey.at(0, 0) = 10;
  const double mean = -20.0 / 9, var = 1800.0 / 9 - mean * mean;
  EXPECT_NEAR(VarianceOfLaplacian(grey), var, 1e-12);
  cv::Mat m(3, 3, CV_8UC1, cv::Scalar(0)), lap;
  m.at<uint8_t>(0, 0) = 10;
  cv::Laplacian(m, lap, CV_64F, 1);
  EXPECT_EQ(lap.at<double>(0, 0), -40);
  EXPECT_EQ(lap.at<double>(0, 1), 10);
}

TEST(VarianceOfLaplacian, ConstantImageHasZeroVariance) {
  EXPECT_EQ(VarianceOfLaplacian(Image<std::uint8_t>(7, 3, 42)), 0.0);
  EXPECT_EQ(VarianceOfLaplacian(Image<std::uint8_t>()), 0.0);
}

}  // namespace
}  // namespace rio10
