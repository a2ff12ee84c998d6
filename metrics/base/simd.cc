#include "metrics/base/simd.h"

#include <algorithm>

namespace rio10 {
namespace {

SimdWidth Detect() {
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
  if (avx2 && avx512) return SimdWidth::kAvx512;
  if (avx2) return SimdWidth::kAvx2;
  return SimdWidth::kScalar;
}

}  // namespace

SimdWidth DetectSimdWidth() {
  static const SimdWidth detected = Detect();
  return detected;
}

SimdWidth SimdWidthCappedAt(int limit) {
  const SimdWidth detected = DetectSimdWidth();
  if (limit < 0) return detected;
  return std::min(static_cast<SimdWidth>(std::min(limit, 2)), detected);
}

}  // namespace rio10
