// The one CPU feature check of the SIMD kernels (metrics/dcre, metrics/pose_novelty_*, the
// per-pixel measures, render/lane_shading, Context's walk): which width a kernel may use,
// detected once, optionally capped (tests run every width).
#pragma once

namespace rio10 {

// Ordered: a wider level implies the narrower ones (AVX2 here also means FMA and SSE4.1;
// AVX-512 means F, BW, DQ and VL, what every AVX-512 CPU since Skylake-SP has).
enum class SimdWidth { kScalar = 0, kAvx2 = 1, kAvx512 = 2 };

// The widest level this CPU runs: AVX-512, else AVX2 with FMA, else scalar (detected once).
SimdWidth DetectSimdWidth();

// DetectSimdWidth capped at `limit` (0 scalar, 1 AVX2, 2 AVX-512; negative = no cap).
SimdWidth SimdWidthCappedAt(int limit);

}  // namespace rio10
