// SPDX-License-Identifier: MIT
#pragma once
// Private: 8-lane float vectors for the detection kernels. GCC vector extensions give one code path: 256-bit AVX
// instructions with GRAINFLOW_ARCH=x86-64-v3, pairs of SSE2 instructions in the portable build. FMA is used
// where the target has it (results then differ from the portable build in the last bits, never run to run).
#include <cstring>

#if defined(__AVX__) || defined(__SSE2__)
#include <immintrin.h>
#endif
#if !defined(__AVX__)
// 32-byte vectors passed without AVX change the calling convention; these are private inline helpers of the
// tracking library (no call crosses a library boundary), so GCC's note about it is noise.
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace grainflow::tracking::detail {

typedef float v8f __attribute__((vector_size(32)));
typedef int v8i __attribute__((vector_size(32)));

inline v8f load8(const float* p) {
  v8f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store8(float* p, v8f v) { std::memcpy(p, &v, sizeof v); }
inline v8f splat8(float x) { return v8f{x, x, x, x, x, x, x, x}; }
/// Lanes 0, 1, …, 7.
inline v8f lane_index8() { return v8f{0, 1, 2, 3, 4, 5, 6, 7}; }

/// a · b + c (fused where the target has FMA).
inline v8f fma8(v8f a, v8f b, v8f c) {
#if defined(__FMA__)
  return (v8f)_mm256_fmadd_ps((__m256)a, (__m256)b, (__m256)c);
#else
  return a * b + c;
#endif
}

inline v8f max8(v8f a, v8f b) {
#if defined(__AVX__)
  return (v8f)_mm256_max_ps((__m256)a, (__m256)b);
#else
  return a > b ? a : b;
#endif
}

/// Keep the lanes of v where m is all ones, zero the others (bitwise, so any finite or not value is cleared).
inline v8f select8(v8i m, v8f v) { return (v8f)(m & (v8i)v); }
inline v8f abs8(v8f v) { return (v8f)((v8i)v & 0x7fffffff); }

/// Bit l set where lane l of the comparison result m is true.
inline unsigned movemask8(v8i m) {
#if defined(__AVX__)
  return unsigned(_mm256_movemask_ps((__m256)m));
#else
  unsigned bits = 0;
  for (int l = 0; l < 8; ++l) bits |= unsigned(m[l] < 0) << l;
  return bits;
#endif
}

/// Sum of the 8 lanes in a fixed order (pairs of halves), so results do not depend on the compiler.
inline float hsum8(v8f v) {
#if defined(__AVX__)
  const __m128 a = _mm_add_ps(_mm256_castps256_ps128((__m256)v), _mm256_extractf128_ps((__m256)v, 1));  // v_i + v_i+4
  const __m128 b = _mm_add_ps(a, _mm_movehl_ps(a, a));      // (a0+a2, a1+a3)
  return _mm_cvtss_f32(_mm_add_ss(b, _mm_movehdup_ps(b)));  // b0 + b1
#else
  const float a = (v[0] + v[4]) + (v[2] + v[6]);
  const float b = (v[1] + v[5]) + (v[3] + v[7]);
  return a + b;
#endif
}
inline float hmax8(v8f v) {
  float m = v[0];
  for (int l = 1; l < 8; ++l) m = v[l] > m ? v[l] : m;
  return m;
}

}  // namespace grainflow::tracking::detail
