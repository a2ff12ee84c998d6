#include "metrics/change_measures.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

// A photo-like image (smooth shading, edges, noise) written as a JPG and read back, so the
// comparison runs on a real decoded file.
ColorImage PhotoLike(int w, int h, unsigned seed, const testing::TempDir& dir) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double fx = 0.01 + 0.05 * u(rng), fy = 0.01 + 0.05 * u(rng), phase = 6 * u(rng);
  const int box_c = static_cast<int>(u(rng) * w), box_r = static_cast<int>(u(rng) * h);
  ColorImage image(w, h);
  std::normal_distribution<double> noise(0, 8);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      double base = 128 + 80 * std::sin(fx * c + phase) * std::cos(fy * r);
      if (std::abs(c - box_c) < w / 6 && std::abs(r - box_r) < h / 6) base = 255 - base;
      auto clamp8 = [](double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); };
      image.at(c, r) = {clamp8(base + noise(rng)), clamp8(0.8 * base + noise(rng)),
                        clamp8(255 - base + noise(rng))};
    }
  }
  const auto path = dir / ("photo" + std::to_string(seed) + ".jpg");
  testing::WriteColorFixture(path, image);
  return testing::ReadColorFixture(path);
}

cv::Mat ToMat(const ColorImage& image) {
  cv::Mat m(image.height, image.width, CV_8UC3);
  for (int r = 0; r < image.height; ++r)
    for (int c = 0; c < image.width; ++c) {
      const Rgb8 p = image.at(c, r);
      m.at<cv::Vec3b>(r, c) = cv::Vec3b(p.b, p.g, p.r);
    }
  return m;
}

double OpenCvMatch(const ColorImage& image, const ColorImage& templ, int method) {
  cv::Mat result;
  cv::matchTemplate(ToMat(image), ToMat(templ), result, method);
  return result.at<float>(0, 0);
}

// OpenCV computes the cross term in float (its result is CV_32F): on near-identical 180x320
// images its NCCOEFF is off by ~1e-6 from the exact value, so the OpenCV comparison allows
// 3e-6 and the exactness is checked against a direct long-double evaluation of the formulas.
constexpr double kOpenCvTolerance = 3e-6;

long double Channel(const Rgb8& p, int c) { return c == 0 ? p.r : c == 1 ? p.g : p.b; }

double ReferenceNssd(const ColorImage& a, const ColorImage& b) {
  long double num = 0, sa = 0, sb = 0;
  for (std::size_t k = 0; k < a.pixels.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const long double x = Channel(a.pixels[k], c), y = Channel(b.pixels[k], c);
      num += (x - y) * (x - y);
      sa += x * x;
      sb += y * y;
    }
  return static_cast<double>(std::min<long double>(1, num / std::sqrt(sa * sb)));
}

double ReferenceNccoeff(const ColorImage& a, const ColorImage& b) {
  const long double n = static_cast<long double>(a.pixels.size());
  long double num = 0, sa = 0, sb = 0;
  for (int c = 0; c < 3; ++c) {
    long double ma = 0, mb = 0;
    for (std::size_t k = 0; k < a.pixels.size(); ++k) {
      ma += Channel(a.pixels[k], c);
      mb += Channel(b.pixels[k], c);
    }
    ma /= n;
    mb /= n;
    for (std::size_t k = 0; k < a.pixels.size(); ++k) {
      const long double x = Channel(a.pixels[k], c) - ma, y = Channel(b.pixels[k], c) - mb;
      num += x * y;
      sa += x * x;
      sb += y * y;
    }
  }
  return static_cast<double>(num / std::sqrt(sa * sb));
}

TEST(ChangeMeasures, NssdAndNccoeffMatchOpenCvOnRealImages) {
  testing::TempDir dir;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const ColorImage a = PhotoLike(180, 320, seed, dir);
    const ColorImage b = PhotoLike(180, 320, seed + 100, dir);
    EXPECT_NEAR(Nssd(a, b), OpenCvMatch(a, b, cv::TM_SQDIFF_NORMED), kOpenCvTolerance) << seed;
    EXPECT_NEAR(Nccoeff(a, b), OpenCvMatch(a, b, cv::TM_CCOEFF_NORMED), kOpenCvTolerance) << seed;
    EXPECT_NEAR(Nssd(a, b), ReferenceNssd(a, b), 1e-12) << seed;
    EXPECT_NEAR(Nccoeff(a, b), ReferenceNccoeff(a, b), 1e-12) << seed;
    // A slightly perturbed copy: NSSD near 0, the cancellation-prone case.
    ColorImage c = a;
    for (std::size_t k = 0; k < c.pixels.size(); k += 7) c.pixels[k].g ^= 3;
    EXPECT_NEAR(Nssd(a, c), OpenCvMatch(a, c, cv::TM_SQDIFF_NORMED), kOpenCvTolerance) << seed;
    EXPECT_NEAR(Nccoeff(a, c), OpenCvMatch(a, c, cv::TM_CCOEFF_NORMED), kOpenCvTolerance) << seed;
    EXPECT_NEAR(Nssd(a, c), ReferenceNssd(a, c), 1e-12) << seed;
    EXPECT_NEAR(Nccoeff(a, c), ReferenceNccoeff(a, c), 1e-12) << seed;
  }
}

TEST(ChangeMeasures, IdenticalImagesGiveZeroAndOne) {
  testing::TempDir dir;
  const ColorImage a = PhotoLike(90, 160, 7, dir);
  EXPECT_EQ(Nssd(a, a), 0.0);
  EXPECT_NEAR(Nccoeff(a, a), 1.0, 1e-12);
}

TEST(ChangeMeasures, DegenerateCasesFollowOpenCv) {
  testing::TempDir dir;
  const ColorImage a = PhotoLike(60, 40, 9, dir);
  const ColorImage black(60, 40);
  const ColorImage grey(60, 40, Rgb8{100, 100, 100});
  for (const auto& [x, y] : {std::pair{a, black},
                             {black, a},
                             {black, black},
                             {grey, a},
                             {a, grey},
                             {grey, grey},
                             {grey, black}}) {
    EXPECT_NEAR(Nssd(x, y), OpenCvMatch(x, y, cv::TM_SQDIFF_NORMED), kOpenCvTolerance);
    EXPECT_NEAR(Nccoeff(x, y), OpenCvMatch(x, y, cv::TM_CCOEFF_NORMED), kOpenCvTolerance);
  }
  // The special cases are exact: OpenCV returns exactly 0 or 1 there.
  EXPECT_EQ(Nssd(a, black), 1.0);
  EXPECT_EQ(Nssd(black, a), 1.0);
  EXPECT_EQ(Nssd(grey, grey), 0.0);
  EXPECT_EQ(Nccoeff(grey, grey), 1.0);
  EXPECT_EQ(Nssd(black, black), 1.0);  // OpenCV: zero energy -> 1
  EXPECT_EQ(Nccoeff(a, grey), 1.0);    // constant template -> 1
  EXPECT_EQ(Nccoeff(grey, a), 0.0);    // constant image -> 0
}

TEST(ChangeMeasures, NssdIsClampedToOne) {
  // Hand count: I = 10 everywhere, I' = 0 except one pixel: sum(I-I')^2 / sqrt(...) > 1.
  ColorImage a(4, 4, Rgb8{10, 10, 10});
  ColorImage b(4, 4);
  b.at(0, 0) = {1, 1, 1};
  EXPECT_EQ(Nssd(a, b), 1.0);
}

TEST(ChangeMeasures, SemanticChangeCountsDifferingLabelledPixels) {
  InstanceImage s(4, 2), s_ref(4, 2);
  // Pixel pairs: (1,1) same, (1,2) differ, (0,3) unlabelled in s, (5,0) unlabelled in ref,
  // (2,2) same, (7,3) differ, (0,0) none, (4,4) same -> 2 of 5 compared differ.
  const int a[] = {1, 1, 0, 5, 2, 7, 0, 4};
  const int b[] = {1, 2, 3, 0, 2, 3, 0, 4};
  for (int k = 0; k < 8; ++k) {
    s.pixels[k] = static_cast<std::uint16_t>(a[k]);
    s_ref.pixels[k] = static_cast<std::uint16_t>(b[k]);
  }
  EXPECT_DOUBLE_EQ(SemanticChange(s, s_ref), 2.0 / 5.0);
  EXPECT_EQ(SemanticChange(s, s), 0.0);
  EXPECT_TRUE(std::isnan(SemanticChange(InstanceImage(4, 2), s_ref)));  // nothing compared
}

TEST(ChangeMeasures, GeometricChangeIsMeanAbsoluteDifferenceWhereBothValid) {
  DepthImage d(3, 1), d_ref(3, 1);
  d.pixels = {1000, 0, 2500};
  d_ref.pixels = {1200, 900, 2400};
  EXPECT_DOUBLE_EQ(GeometricChangeMm(d, d_ref), (200.0 + 100.0) / 2);
  EXPECT_EQ(GeometricChangeMm(d, d), 0.0);
  EXPECT_TRUE(std::isnan(GeometricChangeMm(DepthImage(3, 1), d_ref)));  // nothing compared
}

// The one-pass pair (32-bit blocks, several of them at this size) against a plain 64-bit sum
// of squared differences and the two single measures.
TEST(ChangeMeasures, NssdAndNccoeffInOnePassEqualTheSingleMeasures) {
  std::mt19937 rng(21);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const int saturated : {0, 1}) {
    ColorImage a(540, 250), b(540, 250);  // 135,000 pixels: blocks of 32,768 and a rest
    for (std::size_t k = 0; k < a.pixels.size(); ++k) {
      const auto v = [&] { return static_cast<std::uint8_t>(saturated ? 255 : byte(rng)); };
      a.pixels[k] = {v(), v(), v()};
      b.pixels[k] = {static_cast<std::uint8_t>(byte(rng)), v(), v()};
    }
    const ColorChange both = NssdAndNccoeff(a, b);
    EXPECT_EQ(both.nssd, Nssd(a, b));
    EXPECT_EQ(both.nccoeff, Nccoeff(a, b));
    std::int64_t diff2 = 0, energy_a = 0, energy_b = 0;
    for (std::size_t k = 0; k < a.pixels.size(); ++k) {
      for (const auto& [x, y] : {std::pair{a.pixels[k].r, b.pixels[k].r},
                                 {a.pixels[k].g, b.pixels[k].g},
                                 {a.pixels[k].b, b.pixels[k].b}}) {
        diff2 += (x - y) * (x - y);
        energy_a += x * x;
        energy_b += y * y;
      }
    }
    const double expected = static_cast<double>(diff2) / (std::sqrt(static_cast<double>(energy_a)) *
                                                          std::sqrt(static_cast<double>(energy_b)));
    EXPECT_NEAR(both.nssd, std::min(expected, 1.0), 1e-12);
  }
}

TEST(ChangeMeasures, DifferentSizesAreABrokenCaller) {
  EXPECT_THROW(Nssd(ColorImage(2, 2), ColorImage(2, 3)), std::invalid_argument);
  EXPECT_THROW(GeometricChangeMm(DepthImage(2, 2), DepthImage(3, 2)), std::invalid_argument);
}

}  // namespace
}  // namespace rio10
