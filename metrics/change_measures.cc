#include "metrics/change_measures.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

namespace rio10 {
namespace {

template <typename A, typename B>
void CheckSameSize(const ImageView<A>& a, const ImageView<B>& b, const char* what) {
  if (a.width != b.width || a.height != b.height ||
      a.pixels.size() != static_cast<std::size_t>(a.width) * a.height ||
      b.pixels.size() != static_cast<std::size_t>(b.width) * b.height) {
    throw std::invalid_argument(std::string(what) + ": images of different sizes (" +
                                std::to_string(a.width) + "x" + std::to_string(a.height) + " vs " +
                                std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
  }
}

// Per-channel sums, sums of squares and the cross sum, exact in 64-bit integers
// (540 x 960 x 255^2 is far below 2^63). Summed in 32-bit blocks of kBlockPx pixels
// (kBlockPx x 255^2 < 2^32), which the compiler keeps in registers; integer sums do not depend
// on the order, so the result is the same as one 64-bit sum.
struct Moments {
  std::array<std::int64_t, 3> sum_i{}, sum_t{}, sum2_i{}, sum2_t{}, cross{};
};

constexpr std::size_t kBlockPx = 32768;

Moments ComputeMoments(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  Moments m;
  const std::size_t n = image.pixels.size();
  for (std::size_t begin = 0; begin < n; begin += kBlockPx) {
    const std::size_t end = std::min(n, begin + kBlockPx);
    std::uint32_t sum_i[3] = {}, sum_t[3] = {}, sum2_i[3] = {}, sum2_t[3] = {}, cross[3] = {};
    for (std::size_t k = begin; k < end; ++k) {
      const Rgb8 a = image.pixels[k];
      const Rgb8 b = templ.pixels[k];
      const std::uint32_t ca[3] = {a.r, a.g, a.b};
      const std::uint32_t cb[3] = {b.r, b.g, b.b};
      for (int c = 0; c < 3; ++c) {
        sum_i[c] += ca[c];
        sum_t[c] += cb[c];
        sum2_i[c] += ca[c] * ca[c];
        sum2_t[c] += cb[c] * cb[c];
        cross[c] += ca[c] * cb[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      m.sum_i[c] += sum_i[c];
      m.sum_t[c] += sum_t[c];
      m.sum2_i[c] += sum2_i[c];
      m.sum2_t[c] += sum2_t[c];
      m.cross[c] += cross[c];
    }
  }
  return m;
}

// OpenCV's final normalisation step (templmatch.cpp, common_matchTemplate).
double Normalise(double num, double diff2, double wnd_sum2, double templ_norm, bool sqdiff) {
  const double t =
      diff2 <= std::min(0.5, 10 * FLT_EPSILON * wnd_sum2) ? 0.0 : std::sqrt(diff2) * templ_norm;
  if (std::fabs(num) < t) return num / t;
  if (std::fabs(num) < t * 1.125) return num > 0 ? 1.0 : -1.0;
  return sqdiff ? 1.0 : 0.0;
}

double NssdOfMoments(const Moments& m) {
  std::int64_t s2i = 0, s2t = 0, cross = 0;
  for (int c = 0; c < 3; ++c) {
    s2i += m.sum2_i[c];
    s2t += m.sum2_t[c];
    cross += m.cross[c];
  }
  const double num = static_cast<double>(s2i + s2t - 2 * cross);  // exact sum (I - I')^2
  const double value = Normalise(num, static_cast<double>(s2i), static_cast<double>(s2i),
                                 std::sqrt(static_cast<double>(s2t)), /*sqdiff=*/true);
  return std::clamp(value, 0.0, 1.0);
}

double NccoeffOfMoments(const Moments& m, std::size_t pixels) {
  const double n = static_cast<double>(pixels);
  if (n == 0) return 1.0;
  // Centred sums n * sum(x~ y~) = n * sum(xy) - sum(x) sum(y), exact in 128-bit integers.
  __int128 num_n = 0, var_i_n = 0, var_t_n = 0;
  std::int64_t s2i = 0;
  for (int c = 0; c < 3; ++c) {
    num_n += static_cast<__int128>(m.cross[c]) * static_cast<__int128>(pixels) -
             static_cast<__int128>(m.sum_i[c]) * m.sum_t[c];
    var_i_n += static_cast<__int128>(m.sum2_i[c]) * static_cast<__int128>(pixels) -
               static_cast<__int128>(m.sum_i[c]) * m.sum_i[c];
    var_t_n += static_cast<__int128>(m.sum2_t[c]) * static_cast<__int128>(pixels) -
               static_cast<__int128>(m.sum_t[c]) * m.sum_t[c];
    s2i += m.sum2_i[c];
  }
  const double templ_var = static_cast<double>(var_t_n) / n;  // sum of squared deviations
  // OpenCV: templNorm = sum of per-channel variances (sdv^2) < DBL_EPSILON -> all ones.
  if (templ_var / n < DBL_EPSILON) return 1.0;
  const double num = static_cast<double>(num_n) / n;
  const double diff2 = std::max(static_cast<double>(var_i_n) / n, 0.0);
  return Normalise(num, diff2, static_cast<double>(s2i), std::sqrt(templ_var), /*sqdiff=*/false);
}

}  // namespace

double Nssd(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  CheckSameSize(image, templ, "Nssd");
  return NssdOfMoments(ComputeMoments(image, templ));
}

double Nccoeff(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  CheckSameSize(image, templ, "Nccoeff");
  return NccoeffOfMoments(ComputeMoments(image, templ), image.pixels.size());
}

ColorChange NssdAndNccoeff(ImageView<Rgb8> image, ImageView<Rgb8> templ) {
  CheckSameSize(image, templ, "NssdAndNccoeff");
  const Moments m = ComputeMoments(image, templ);
  return {NssdOfMoments(m), NccoeffOfMoments(m, image.pixels.size())};
}

double SemanticChange(ImageView<std::uint16_t> instance_ids, ImageView<std::uint16_t> ref_ids) {
  CheckSameSize(instance_ids, ref_ids, "SemanticChange");
  std::int64_t both = 0, differ = 0;
  for (std::size_t k = 0; k < instance_ids.pixels.size(); ++k) {
    const std::uint16_t a = instance_ids.pixels[k];
    const std::uint16_t b = ref_ids.pixels[k];
    if (a == 0 || b == 0) continue;
    ++both;
    differ += a != b;
  }
  return both == 0 ? std::numeric_limits<double>::quiet_NaN()
                   : static_cast<double>(differ) / static_cast<double>(both);
}

double GeometricChangeMm(DepthView depth_mm, DepthView ref_depth_mm) {
  CheckSameSize(depth_mm, ref_depth_mm, "GeometricChangeMm");
  std::int64_t both = 0, sum_abs_mm = 0;
  for (std::size_t k = 0; k < depth_mm.pixels.size(); ++k) {
    const int a = depth_mm.pixels[k];
    const int b = ref_depth_mm.pixels[k];
    if (a == 0 || b == 0) continue;
    ++both;
    sum_abs_mm += std::abs(a - b);
  }
  return both == 0 ? std::numeric_limits<double>::quiet_NaN()
                   : static_cast<double>(sum_abs_mm) / static_cast<double>(both);
}

}  // namespace rio10
