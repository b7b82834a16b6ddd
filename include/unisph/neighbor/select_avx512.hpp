#pragma once
/// AVX-512 and AVX2 candidate selection for the pair builder (3D, float, no periodic axis): the
/// squared distances of 16 (8) candidates per instruction and a compress (a lane permutation) of
/// the survivors (index, r^2, offset), without a branch per candidate. Compiled for their
/// instruction sets whatever the build's -march and used only when the CPU has them (checked
/// once at run time: AVX-512 first, then AVX2); PairBuilder falls back to its portable loops
/// otherwise. The arithmetic is that of the portable loop (d = x_i - x_j, r^2 = (dx^2 + dy^2)
/// + dz^2, no fused multiply-add), so both paths accept exactly the same pairs.
#include <cstdint>

#include "unisph/core/types.hpp"

#if defined(__GNUC__) && !defined(__clang__) && (defined(__x86_64__) || defined(__i386__))
#define UNISPH_HAVE_AVX512_SELECT 1
#include <immintrin.h>
#else
#define UNISPH_HAVE_AVX512_SELECT 0
#endif

/// Keeps a function's multiplies and adds unfused (GCC contracts them into FMA where the target
/// has it, e.g. -march=native), so that the portable and the AVX-512 selection, and the tests'
/// brute force, round the squared distance the same way.
#if defined(__GNUC__) && !defined(__clang__)
#define UNISPH_NO_FP_CONTRACT __attribute__((optimize("fp-contract=off")))
#else
#define UNISPH_NO_FP_CONTRACT
#endif

namespace unisph::detail {

/// |d|^2 summed axis by axis (x, then y, then z) and never contracted into FMAs: the rounding of
/// PairBuilder's selection (portable and AVX-512), for the other places that decide "inside the
/// support" (build_neighbor_list, IncompressibleSolver::for_each_fluid_near), so that a pair
/// within an ulp of the support is in all of them or in none, in native builds too.
template <class V>
UNISPH_NO_FP_CONTRACT inline typename V::Scalar squared_norm_unfused(const V& d) {
  typename V::Scalar s = 0;
  for (int a = 0; a < V::RowsAtCompileTime; ++a) s += d[a] * d[a];
  return s;
}

#if UNISPH_HAVE_AVX512_SELECT
#define UNISPH_CPU_SUPPORTS(feature) __builtin_cpu_supports(feature)
#else
#define UNISPH_CPU_SUPPORTS(feature) false
#endif

/// True when the running CPU supports AVX2 (and this compiler can target it); checked once.
inline bool cpu_has_avx2() {
  static const bool has = UNISPH_CPU_SUPPORTS("avx2");
  return has;
}

/// True when the running CPU supports AVX-512F (and this compiler can target it); checked once.
inline bool cpu_has_avx512() {
  static const bool has = UNISPH_CPU_SUPPORTS("avx512f");
  return has;
}

#if UNISPH_HAVE_AVX512_SELECT
/// Selects the candidates k with |x - c_k|^2 < lim and cj[k] != self and writes them, in
/// ascending k, compressed: their indices cj[k] to j_out, r^2 to r2_out and the offsets x - c_k
/// to dx_out, dy_out, dz_out; returns how many. Every output needs room for nc rounded up to
/// 16. (Writing the survivors' values, not their positions k, spares the builder a gather.)
__attribute__((target("avx512f"), optimize("fp-contract=off"))) inline Index select_survivors_avx512(
    const float* cx, const float* cy, const float* cz, const Index* cj, Index nc, float x, float y, float z, float lim,
    Index self, Index* j_out, float* r2_out, float* dx_out, float* dy_out, float* dz_out) {
  static_assert(sizeof(Index) == 4, "the index compress works on 32-bit indices");
  const __m512 X = _mm512_set1_ps(x), Y = _mm512_set1_ps(y), Z = _mm512_set1_ps(z), L = _mm512_set1_ps(lim);
  const __m512i self_v = _mm512_set1_epi32(self);
  Index nk = 0;
  for (Index k = 0; k < nc; k += 16) {
    const Index left = nc - k;
    const __mmask16 valid = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1u);
    const __m512 dx = _mm512_sub_ps(X, _mm512_maskz_loadu_ps(valid, cx + k));
    const __m512 dy = _mm512_sub_ps(Y, _mm512_maskz_loadu_ps(valid, cy + k));
    const __m512 dz = _mm512_sub_ps(Z, _mm512_maskz_loadu_ps(valid, cz + k));
    __m512 s = _mm512_mul_ps(dx, dx);
    s = _mm512_add_ps(s, _mm512_mul_ps(dy, dy));
    s = _mm512_add_ps(s, _mm512_mul_ps(dz, dz));
    const __m512i j = _mm512_maskz_loadu_epi32(valid, cj + k);
    const __mmask16 in = _mm512_mask_cmp_ps_mask(valid, s, L, _CMP_LT_OQ) & _mm512_cmpneq_epi32_mask(j, self_v);
    _mm512_storeu_si512(j_out + nk, _mm512_maskz_compress_epi32(in, j));
    _mm512_storeu_ps(r2_out + nk, _mm512_maskz_compress_ps(in, s));
    _mm512_storeu_ps(dx_out + nk, _mm512_maskz_compress_ps(in, dx));
    _mm512_storeu_ps(dy_out + nk, _mm512_maskz_compress_ps(in, dy));
    _mm512_storeu_ps(dz_out + nk, _mm512_maskz_compress_ps(in, dz));
    nk += static_cast<Index>(__builtin_popcount(static_cast<unsigned>(in)));
  }
  return nk;
}

/// The lane permutations of an 8-lane left-pack, one per mask: entry m holds, in its byte l,
/// the index of the l-th set bit of m (the lanes past the popcount: 0, never used).
struct LeftPackTable {
  std::uint64_t perm[256];
  constexpr LeftPackTable() : perm{} {
    for (unsigned m = 0; m < 256; ++m) {
      std::uint64_t p = 0;
      unsigned l = 0;
      for (unsigned b = 0; b < 8; ++b)
        if (m & (1u << b)) p |= std::uint64_t(b) << (8 * l++);
      perm[m] = p;
    }
  }
};
inline constexpr LeftPackTable left_pack_table{};

/// select_survivors_avx512 for CPUs with AVX2 only: 8 candidates per instruction, the survivors
/// packed by a lane permutation from left_pack_table (AVX2 has no compress). The same
/// arithmetic (unfused, x then y then z), so it accepts exactly the pairs of the portable loop
/// and writes them in the same order. Every output needs room for nc rounded up to 8.
__attribute__((target("avx2"), optimize("fp-contract=off"))) inline Index select_survivors_avx2(
    const float* cx, const float* cy, const float* cz, const Index* cj, Index nc, float x, float y, float z, float lim,
    Index self, Index* j_out, float* r2_out, float* dx_out, float* dy_out, float* dz_out) {
  static_assert(sizeof(Index) == 4, "the index permutation works on 32-bit indices");
  const __m256 X = _mm256_set1_ps(x), Y = _mm256_set1_ps(y), Z = _mm256_set1_ps(z), L = _mm256_set1_ps(lim);
  const __m256i self_v = _mm256_set1_epi32(self);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  Index nk = 0;
  for (Index k = 0; k < nc; k += 8) {
    const Index left = nc - k;
    __m256 cxv, cyv, czv;
    __m256i j, valid = _mm256_set1_epi32(-1);
    if (left >= 8) {
      cxv = _mm256_loadu_ps(cx + k);
      cyv = _mm256_loadu_ps(cy + k);
      czv = _mm256_loadu_ps(cz + k);
      j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cj + k));
    } else {  // the last lanes masked off the loads (a masked load does not touch them)
      valid = _mm256_cmpgt_epi32(_mm256_set1_epi32(left), lane);
      cxv = _mm256_maskload_ps(cx + k, valid);
      cyv = _mm256_maskload_ps(cy + k, valid);
      czv = _mm256_maskload_ps(cz + k, valid);
      j = _mm256_maskload_epi32(reinterpret_cast<const int*>(cj + k), valid);
    }
    const __m256 dx = _mm256_sub_ps(X, cxv), dy = _mm256_sub_ps(Y, cyv), dz = _mm256_sub_ps(Z, czv);
    __m256 s = _mm256_mul_ps(dx, dx);
    s = _mm256_add_ps(s, _mm256_mul_ps(dy, dy));
    s = _mm256_add_ps(s, _mm256_mul_ps(dz, dz));
    const __m256i in_v = _mm256_andnot_si256(_mm256_cmpeq_epi32(j, self_v),
                                             _mm256_and_si256(valid, _mm256_castps_si256(_mm256_cmp_ps(s, L, _CMP_LT_OQ))));
    // No branch on an empty vector: about half of them are, in no order a predictor learns,
    // and the stores of an empty one cost less than its mispredictions (docs/performance.md 0i).
    const unsigned in = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(in_v)));
    const __m256i perm = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(left_pack_table.perm[in])));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(j_out + nk), _mm256_permutevar8x32_epi32(j, perm));
    _mm256_storeu_ps(r2_out + nk, _mm256_permutevar8x32_ps(s, perm));
    _mm256_storeu_ps(dx_out + nk, _mm256_permutevar8x32_ps(dx, perm));
    _mm256_storeu_ps(dy_out + nk, _mm256_permutevar8x32_ps(dy, perm));
    _mm256_storeu_ps(dz_out + nk, _mm256_permutevar8x32_ps(dz, perm));
    nk += static_cast<Index>(__builtin_popcount(in));
  }
  return nk;
}
#endif

}  // namespace unisph::detail
