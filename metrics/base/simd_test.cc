#include "metrics/base/simd.h"

#include <gtest/gtest.h>

namespace rio10 {
namespace {

TEST(SimdWidth, DetectedMatchesTheCpuAndCapsNeverWiden) {
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") &&
                      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                      __builtin_cpu_supports("avx512vl");
  const SimdWidth expected = avx512 ? SimdWidth::kAvx512
                             : avx2 ? SimdWidth::kAvx2
                                    : SimdWidth::kScalar;
  EXPECT_EQ(DetectSimdWidth(), expected);
  EXPECT_EQ(SimdWidthCappedAt(-1), expected);
  EXPECT_EQ(SimdWidthCappedAt(0), SimdWidth::kScalar);
  EXPECT_EQ(SimdWidthCappedAt(1), std::min(SimdWidth::kAvx2, expected));
  EXPECT_EQ(SimdWidthCappedAt(2), expected);
  EXPECT_EQ(SimdWidthCappedAt(7), expected);
}

}  // namespace
}  // namespace rio10
