#include "metrics/base/adler32.h"

#include <immintrin.h>
#include <zlib.h>

#include <algorithm>

#include "metrics/base/simd.h"

namespace rio10 {
namespace {

constexpr std::uint32_t kBase = 65521;
// The most bytes before s2 could pass 2^32 (zlib's NMAX), in whole 32-byte blocks.
constexpr std::size_t kChunkBytes = 5552 / 32 * 32;

__attribute__((target("avx2"))) std::uint64_t LaneSum(__m256i v) {
  alignas(32) std::uint32_t lanes[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
  std::uint64_t sum = 0;
  for (const std::uint32_t lane : lanes) sum += lane;
  return sum;
}

// Over a chunk of B blocks of 32 bytes, s1 grows by the byte sum and s2 by n s1 plus
// sum_k (n - k) x_k = 32 sum_j (B - 1 - j) S_j + sum_j sum_i (32 - i) x_(32 j + i), S_j a
// block's sum: the first term accumulates the running block sums, the second is pmaddubsw
// with weights 32 .. 1. Lanes stay far below 2^32 (at most 173 blocks).
__attribute__((target("avx2"))) std::uint32_t Adler32Avx2(std::uint32_t adler,
                                                          const unsigned char* bytes,
                                                          std::size_t size) {
  std::uint64_t s1 = adler & 0xFFFF, s2 = adler >> 16;
  const __m256i zero = _mm256_setzero_si256();
  const __m256i ones = _mm256_set1_epi16(1);
  const __m256i weights =
      _mm256_setr_epi8(32, 31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14,
                       13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1);
  while (size >= 32) {
    const std::size_t n = std::min(size, kChunkBytes) / 32 * 32;
    __m256i block_sums = zero, running = zero, weighted = zero;
    for (std::size_t at = 0; at < n; at += 32) {
      const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bytes + at));
      running = _mm256_add_epi32(running, block_sums);
      block_sums = _mm256_add_epi32(block_sums, _mm256_sad_epu8(x, zero));
      weighted =
          _mm256_add_epi32(weighted, _mm256_madd_epi16(_mm256_maddubs_epi16(x, weights), ones));
    }
    s2 += s1 * n + 32 * LaneSum(running) + LaneSum(weighted);
    s1 += LaneSum(block_sums);
    s1 %= kBase;
    s2 %= kBase;
    bytes += n;
    size -= n;
  }
  for (std::size_t i = 0; i < size; ++i) {
    s1 += bytes[i];
    s2 += s1;
  }
  s1 %= kBase;
  s2 %= kBase;
  return static_cast<std::uint32_t>((s2 << 16) | s1);
}

}  // namespace

std::uint32_t Adler32(std::uint32_t adler, const unsigned char* bytes, std::size_t size) {
  if (DetectSimdWidth() >= SimdWidth::kAvx2) return Adler32Avx2(adler, bytes, size);
  return static_cast<std::uint32_t>(adler32_z(adler, bytes, size));
}

}  // namespace rio10
