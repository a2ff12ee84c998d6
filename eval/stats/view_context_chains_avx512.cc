// The AVX-512 walk of view_context_chains.h: eight chains, one per 64-bit lane. The registers
// hold each chain's top four kept points and its next point (and the one after it, fetched
// ahead, so that a push does not wait on memory); the kept points' indices are in
// ChainBuffers::stack. The 2D side and the band are view_context_chains.cc's operations in
// the same order, lane by lane (and the file is built without fused multiply-adds).
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_*() and trip -Wmaybe-uninitialized.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "eval/stats/view_context_chains.h"

#define RIO10_AVX512 __attribute__((target("avx2,avx512f,avx512vl")))

namespace rio10::view_context {
namespace {

static_assert(sizeof(LinePoint) == 5 * sizeof(double), "gathers step 5 doubles a point");
static_assert(offsetof(LinePoint, u) == 0 && offsetof(LinePoint, z) == sizeof(double));
constexpr int kDoublesPerPoint = 5;

// One point per lane.
struct Lanes {
  __m512d u, z, z_scaled, r;
};
// The same, without what follows from u and z.
struct PlainLanes {
  __m512d u, z;
};

// `keep`, with the lanes of `take` from `other`.
RIO10_AVX512 inline Lanes Blend(__mmask8 take, const Lanes& keep, const Lanes& other) {
  return {_mm512_mask_blend_pd(take, keep.u, other.u), _mm512_mask_blend_pd(take, keep.z, other.z),
          _mm512_mask_blend_pd(take, keep.z_scaled, other.z_scaled),
          _mm512_mask_blend_pd(take, keep.r, other.r)};
}

RIO10_AVX512 inline PlainLanes Blend(__mmask8 take, const PlainLanes& keep,
                                     const PlainLanes& other) {
  return {_mm512_mask_blend_pd(take, keep.u, other.u), _mm512_mask_blend_pd(take, keep.z, other.z)};
}

// z_scaled and r of u and z, as Chain::Add computes them.
RIO10_AVX512 inline Lanes Complete(const PlainLanes& p, __m512d sqrt_g) {
  const __m512d z_scaled = _mm512_mul_pd(sqrt_g, p.z);
  return {p.u, p.z, z_scaled, _mm512_add_pd(_mm512_abs_pd(p.u), z_scaled)};
}

// The points of ChainBuffers::points at `index` in the lanes of `lanes` (zeros elsewhere).
RIO10_AVX512 inline PlainLanes Gather(__mmask8 lanes, __m256i index, const double* points) {
  const __m256i offset = _mm256_mullo_epi32(index, _mm256_set1_epi32(kDoublesPerPoint));
  return {_mm512_mask_i32gather_pd(_mm512_setzero_pd(), lanes, offset, points, 8),
          _mm512_mask_i32gather_pd(_mm512_setzero_pd(), lanes, offset, points + 1, 8)};
}

}  // namespace

RIO10_AVX512 void RunChainsAvx512(ChainBuffers& buffers, std::size_t count,
                                  const LineGeometry& geometry, ChainCounters& counters) {
  Chain* chains = buffers.chains.data();
  const LinePoint* all_points = buffers.points.data();
  const double* points = &all_points->u;
  std::int32_t* stack = buffers.stack.data();
  const int stride = static_cast<int>(buffers.stride);
  alignas(64) double sqrt_g[kChainsAtOnce], band_length[kChainsAtOnce], band_norm[kChainsAtOnce];
  alignas(32) std::int32_t first[kChainsAtOnce], end[kChainsAtOnce], stack_first[kChainsAtOnce];
  for (std::size_t k = 0; k < kChainsAtOnce; ++k) {
    const bool used = k < count;
    sqrt_g[k] = used ? chains[k].sqrt_g : 1.0;
    band_length[k] = used ? chains[k].band_length : 0.0;
    band_norm[k] = used ? chains[k].band_norm : 0.0;
    first[k] = static_cast<std::int32_t>(k) * stride;
    end[k] = first[k] + (used ? static_cast<std::int32_t>(chains[k].count) : 0);
    stack_first[k] = static_cast<std::int32_t>(k) * (stride + 1);
  }
  const __m512d lane_sqrt_g = _mm512_load_pd(sqrt_g);
  const __m512d lane_band_length = _mm512_load_pd(band_length);
  const __m512d lane_band_norm = _mm512_load_pd(band_norm);
  const __m256i lane_end = _mm256_load_si256(reinterpret_cast<const __m256i*>(end));
  const __m256i lane_stack = _mm256_load_si256(reinterpret_cast<const __m256i*>(stack_first));
  const __m256i one = _mm256_set1_epi32(1), two_i = _mm256_set1_epi32(2);
  const __m256i four = _mm256_set1_epi32(4);

  __m256i next = _mm256_load_si256(reinterpret_cast<const __m256i*>(first));
  __m256i size = _mm256_setzero_si256();
  const Lanes zero = {_mm512_setzero_pd(), _mm512_setzero_pd(), _mm512_setzero_pd(),
                      _mm512_setzero_pd()};
  // The top kept point, the second, third and fourth.
  Lanes m = zero, a = zero;
  PlainLanes c = {zero.u, zero.z}, d = c;
  __mmask8 active = _mm256_cmplt_epi32_mask(next, lane_end);
  Lanes b = Complete(Gather(active, next, points), lane_sqrt_g);
  std::size_t steps = 0, exact = 0;
  while (active != 0) {
    const __mmask8 two = active & _mm256_cmpge_epi32_mask(size, two_i);
    const __m256i after = _mm256_add_epi32(next, one);
    const Lanes b_after = Complete(
        Gather(active & _mm256_cmplt_epi32_mask(after, lane_end), after, points), lane_sqrt_g);

    const __m512d dum = _mm512_sub_pd(m.u, a.u), dzm = _mm512_sub_pd(m.z, a.z);
    const __m512d dub = _mm512_sub_pd(b.u, a.u), dzb = _mm512_sub_pd(b.z, a.z);
    const __m512d side =
        _mm512_mul_pd(_mm512_sub_pd(_mm512_mul_pd(dub, dzm), _mm512_mul_pd(dzb, dum)),
                      _mm512_sub_pd(_mm512_mul_pd(a.u, b.z), _mm512_mul_pd(a.z, b.u)));
    const __m512d p = _mm512_max_pd(_mm512_max_pd(a.r, m.r), b.r);
    const __m512d length =
        _mm512_add_pd(_mm512_add_pd(_mm512_abs_pd(dub), _mm512_abs_pd(dum)),
                      _mm512_add_pd(_mm512_abs_pd(_mm512_sub_pd(b.z_scaled, a.z_scaled)),
                                    _mm512_abs_pd(_mm512_sub_pd(m.z_scaled, a.z_scaled))));
    const __m512d band = _mm512_mul_pd(
        _mm512_mul_pd(length, _mm512_mul_pd(p, p)),
        _mm512_add_pd(_mm512_mul_pd(length, lane_band_length), _mm512_mul_pd(p, lane_band_norm)));
    const __mmask8 flat =
        _mm512_cmp_pd_mask(a.z, m.z, _CMP_EQ_OQ) & _mm512_cmp_pd_mask(m.z, b.z, _CMP_EQ_OQ);
    __mmask8 in = _mm512_cmp_pd_mask(side, band, _CMP_GT_OS) | flat;
    const __mmask8 out =
        _mm512_cmp_pd_mask(side, _mm512_sub_pd(_mm512_setzero_pd(), band), _CMP_LT_OS);
    const __mmask8 unsure = two & static_cast<__mmask8>(~(in | out));
    steps += static_cast<std::size_t>(__builtin_popcount(two));
    if (unsure != 0) {
      alignas(32) std::int32_t lane_size[kChainsAtOnce], lane_next[kChainsAtOnce];
      _mm256_store_si256(reinterpret_cast<__m256i*>(lane_size), size);
      _mm256_store_si256(reinterpret_cast<__m256i*>(lane_next), next);
      for (std::size_t k = 0; k < kChainsAtOnce; ++k) {
        if (((unsure >> k) & 1) == 0) continue;
        ++exact;
        const std::int32_t* kept = stack + stack_first[k];
        const bool inside =
            ExactInside(geometry, chains[k], all_points[kept[lane_size[k] - 2]],
                        all_points[kept[lane_size[k] - 1]], all_points[lane_next[k]]);
        in = static_cast<__mmask8>(inside ? in | (1u << k) : in & ~(1u << k));
      }
    }
    const __mmask8 pop = two & in;
    const __mmask8 push = active & static_cast<__mmask8>(~pop);

    _mm256_mask_i32scatter_epi32(stack, push, _mm256_add_epi32(lane_stack, size), next, 4);
    size = _mm256_mask_add_epi32(_mm256_mask_sub_epi32(size, pop, size, one), push, size, one);
    // push: d <- c, c <- a, a <- m, m <- b; pop: m <- a, a <- c, c <- d, d <- the kept point
    // below (fetched two steps before a can need it)
    PlainLanes d_new = Blend(push, d, PlainLanes{c.u, c.z});
    const __mmask8 refill = pop & _mm256_cmpge_epi32_mask(size, four);
    if (refill != 0) {
      const __m256i below = _mm256_mmask_i32gather_epi32(
          _mm256_setzero_si256(), refill,
          _mm256_sub_epi32(_mm256_add_epi32(lane_stack, size), four), stack, 4);
      d_new = Blend(refill, d_new, Gather(refill, below, points));
    }
    const PlainLanes c_new = Blend(pop, Blend(push, c, PlainLanes{a.u, a.z}), d);
    const Lanes a_new = Blend(pop, Blend(push, a, m), Complete(c, lane_sqrt_g));
    m = Blend(pop, Blend(push, m, b), a);
    a = a_new;
    c = c_new;
    d = d_new;
    b = Blend(push, b, b_after);
    next = _mm256_mask_add_epi32(next, push, next, one);
    active = _mm256_cmplt_epi32_mask(next, lane_end);
  }
  alignas(32) std::int32_t lane_size[kChainsAtOnce];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lane_size), size);
  for (std::size_t k = 0; k < count; ++k) {
    Chain& chain = chains[k];
    chain.size = static_cast<std::uint32_t>(lane_size[k]);
    const std::int32_t* kept = stack + stack_first[k];
    for (std::uint32_t j = 0; j < chain.size; ++j) chain.kept[j] = all_points[kept[j]];
  }
  counters.steps += steps;
  counters.exact += exact;
}

}  // namespace rio10::view_context
