#pragma once
/// AVX-512 candidate selection for the pair builder (3D, float, no periodic axis): the squared
/// distances of 16 candidates per instruction and a compress of the survivors (index, r^2,
/// offset), without a branch per candidate. Compiled for AVX-512 whatever the build's -march
/// and used only when the CPU has it (checked once at run time); PairBuilder falls back to its
/// portable loops otherwise. The arithmetic is that of the portable loop (d = x_i - x_j, r^2 = (dx^2 + dy^2)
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

/// True when the running CPU supports AVX-512F (and this compiler can target it).
inline bool cpu_has_avx512() {
#if UNISPH_HAVE_AVX512_SELECT
  static const bool has = __builtin_cpu_supports("avx512f");
  return has;
#else
  return false;
#endif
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
#endif

}  // namespace unisph::detail
