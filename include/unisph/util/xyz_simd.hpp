#pragma once
/// Row sums over a pair table with one pair per 128-bit vector (3D float, AVX2 + FMA builds;
/// 2D float: two pairs per vector, row_sum_xy):
/// a pair's three gradient components are one load, and so are its neighbour's three values,
/// so the neighbour's values need no gather and the gradients no de-interleave. The compiler's
/// 8-lane loops gathered each component with scalar loads and inserts (perf: the PPE's
/// residual pass was bound by them); measured in docs/performance.md ("0i").
///
/// A 16-byte load of three floats reads one float past them. That fourth lane is never summed,
/// and where the float past them may lie past its array (a row's last pair, the last
/// particle's values) load3 reads exactly three. UNISPH_XYZ_SIMD is 0 elsewhere, and the
/// callers keep their portable loops.
#include "unisph/core/types.hpp"

#if defined(__AVX2__) && defined(__FMA__)
#define UNISPH_XYZ_SIMD 1
#include <immintrin.h>
#else
#define UNISPH_XYZ_SIMD 0
#endif

#if UNISPH_XYZ_SIMD
namespace unisph::xyz {

/// Exactly the three floats at p (lane 3 = 0).
inline __m128 load3(const float* p) {
  return _mm_movelh_ps(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(p)), _mm_load_ss(p + 2));
}
/// The three floats at p and the one after it (which must be readable).
inline __m128 load4(const float* p) { return _mm_loadu_ps(p); }

/// Lanes 0-2 of s as a vector.
inline Vec<3, float> to_vec(__m128 s) {
  alignas(16) float r[4];
  _mm_store_ps(r, s);
  return Vec<3, float>(r[0], r[1], r[2]);
}
/// Lanes 0 + 1 + 2 of s.
inline float sum3(__m128 s) {
  const Vec<3, float> v = to_vec(s);
  return v[0] + v[1] + v[2];
}

/// The values of particle j of a 3-float-per-particle array of n particles (the last one read
/// exactly).
inline __m128 values(const float* u, Index j, Index n) { return j + 1 < n ? load4(u + 3 * j) : load3(u + 3 * j); }
/// The gradient of pair k of a row ending at ke (the row's last pair read exactly).
inline __m128 grad(const float* g, Index k, Index ke) { return k + 1 < ke ? load4(g + 3 * k) : load3(g + 3 * k); }

/// sum_k coef(k) * g_k over the pairs [kb, ke) of a row, lane by lane (g: three floats per
/// pair, `slots` pairs in the array; coef(k) a vector: a broadcast factor, or a neighbour's
/// values). Four accumulators; the last pair goes to the second. Its gradient is read with
/// one 16-byte load unless the row is the array's last (ke == slots), where it is read exactly.
template <class Coef>
inline __m128 row_sum(const float* g, Index kb, Index ke, Index slots, Coef&& coef) {
  __m128 a0 = _mm_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
  if (ke <= kb) return a0;
  const Index kl = ke - 1;
  Index k = kb;
  for (; k + 4 <= kl; k += 4) {
    a0 = _mm_fmadd_ps(coef(k), load4(g + 3 * k), a0);
    a1 = _mm_fmadd_ps(coef(k + 1), load4(g + 3 * k + 3), a1);
    a2 = _mm_fmadd_ps(coef(k + 2), load4(g + 3 * k + 6), a2);
    a3 = _mm_fmadd_ps(coef(k + 3), load4(g + 3 * k + 9), a3);
  }
  for (; k < kl; ++k) a0 = _mm_fmadd_ps(coef(k), load4(g + 3 * k), a0);
  a1 = _mm_fmadd_ps(coef(kl), ke < slots ? load4(g + 3 * kl) : load3(g + 3 * kl), a1);
  return _mm_add_ps(_mm_add_ps(a0, a1), _mm_add_ps(a2, a3));
}

// ---- 2D float: two pairs per vector --------------------------------------------------------
// A pair's two gradient components (and a particle's two values) are 8 bytes: two pairs fill a
// 128-bit vector, and nothing is read past an array (8-byte loads where one pair is left).

/// The two floats at p in lanes 0-1 (lanes 2-3 = 0).
inline __m128 load2(const float* p) { return _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(p))); }

/// sum_k coef(k) * g_k over the pairs [kb, ke) of a row of 2D pairs (two floats each), two pairs
/// per vector: coef(k) gives pair k's coefficients in lanes 0-1 (a broadcast factor, or a
/// neighbour's two values), and pairs k, k + 1 are joined into one vector. Returns the sum in
/// lanes 0-1.
template <class Coef>
inline __m128 row_sum_xy(const float* g, Index kb, Index ke, Coef&& coef) {
  const auto two = [&](Index k) { return _mm_movelh_ps(coef(k), coef(k + 1)); };
  __m128 a0 = _mm_setzero_ps(), a1 = a0;
  Index k = kb;
  for (; k + 4 <= ke; k += 4) {
    a0 = _mm_fmadd_ps(two(k), _mm_loadu_ps(g + 2 * k), a0);
    a1 = _mm_fmadd_ps(two(k + 2), _mm_loadu_ps(g + 2 * k + 4), a1);
  }
  if (k + 2 <= ke) {
    a0 = _mm_fmadd_ps(two(k), _mm_loadu_ps(g + 2 * k), a0);
    k += 2;
  }
  if (k < ke) a1 = _mm_fmadd_ps(coef(k), load2(g + 2 * k), a1);
  const __m128 s = _mm_add_ps(a0, a1);
  return _mm_add_ps(s, _mm_movehl_ps(s, s));
}

/// Lanes 0-1 of s as a vector.
inline Vec<2, float> to_vec2(__m128 s) {
  alignas(16) float r[4];
  _mm_store_ps(r, s);
  return Vec<2, float>(r[0], r[1]);
}
/// Lanes 0 + 1 of s.
inline float sum2(__m128 s) { return _mm_cvtss_f32(_mm_add_ss(s, _mm_movehdup_ps(s))); }

}  // namespace unisph::xyz
#endif
