#include "engine/pair_scan.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "engine/target_clones.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>

namespace hopper {

namespace {
// bits lo .. hi - 1 of a word (0 <= lo < hi <= 64)
inline uint64_t bits_from_to(size_t lo, size_t hi) {
  const uint64_t below_hi = hi == 64 ? ~uint64_t{0} : (uint64_t{1} << hi) - 1;
  return below_hi & ~((uint64_t{1} << lo) - 1);
}

// the held bits lo .. hi - 1 of word w set to those of `bits` (the others
// of `bits` 0); returns the bits lo .. hi - 1 the word had. A word only
// partly the scan's is changed atomically where it holds entries beyond
// the thread's own, which another thread may scan at the same time
inline uint64_t put_held(const HeldBits& h, size_t w, size_t lo, size_t hi, uint64_t bits) {
  uint64_t* __restrict held = h.words;
  const uint64_t in = bits_from_to(lo, hi);
  if (in == ~uint64_t{0}) {
    const uint64_t was = held[w];
    held[w] = bits;
    return was;
  }
  if (64 * w >= h.own_first && 64 * w + 64 <= h.own_last) {
    const uint64_t was = held[w];
    held[w] = (was & ~in) | bits;
    return was & in;
  }
  std::atomic_ref<uint64_t> a(held[w]);
  uint64_t was = a.load(std::memory_order_relaxed);
  while (!a.compare_exchange_weak(was, (was & ~in) | bits, std::memory_order_relaxed)) {
  }
  return was & in;
}

// every held bit of entries k0 .. k0 + n - 1 set (their springs all
// cleared: the reference loop's way)
void mark_held(const HeldBits& held, size_t k0, size_t n) {
  for (size_t k = k0, end = k0 + n; k < end;) {
    const size_t base = k & ~size_t{63}, lo = k - base, hi = std::min<size_t>(64, end - base);
    put_held(held, base / 64, lo, hi, bits_from_to(lo, hi));
    k = base + hi;
  }
}

// the held bits of entries base + lo .. base + hi - 1 set to the word's
// bits (bit q: entry base + q touches; base a multiple of 64), the springs
// of those apart whose bit was set cleared (pair_scan.h)
inline void settle_word(uint64_t bits, size_t base, size_t lo, size_t hi, double* __restrict ds,
                        const HeldBits& held) {
  for (uint64_t gone = put_held(held, base / 64, lo, hi, bits) & ~bits; gone != 0;
       gone &= gone - 1)
    ds[base + static_cast<size_t>(__builtin_ctzll(gone))] = 0.0;
}
}  // namespace

size_t scan_touching_scalar(size_t k0, size_t n, const uint32_t* __restrict owner,
                            const uint32_t* __restrict col, const double* __restrict x,
                            const double* __restrict y, const double* __restrict R,
                            double* __restrict ds, const HeldBits& held,
                            uint32_t* __restrict sel, double* __restrict sel_ds) {
  size_t t = 0;
  for (size_t q = 0; q < n; ++q) {
    const uint32_t k = static_cast<uint32_t>(k0 + q), i = owner[k], j = col[k];
    const double dx = x[j] - x[i], dy = y[j] - y[i], r = R[k];
    sel[t] = k;
    sel_ds[t] = ds[k];
    t += !(dx * dx + dy * dy >= r * r);
  }
  for (size_t q = 0; q < n; ++q) ds[k0 + q] = 0.0;
  mark_held(held, k0, n);
  return t;
}

namespace {
// entries kq + q .. kq + m - 1 tested one at a time into the bits q .. m - 1
inline uint64_t test_into_word(size_t kq, size_t q, size_t m, const uint32_t* __restrict owner,
                               const uint32_t* __restrict col, const double* __restrict x,
                               const double* __restrict y, const double* __restrict R) {
  uint64_t bits = 0;
  for (; q < m; ++q) {
    const uint32_t i = owner[kq + q], j = col[kq + q];
    const double dx = x[j] - x[i], dy = y[j] - y[i], r = R[kq + q];
    bits |= static_cast<uint64_t>(!(dx * dx + dy * dy >= r * r)) << q;
  }
  return bits;
}

// the touching entries of a word (bit q: entry kq + q) appended at sel + t,
// sel_ds + t, in entry order; returns the new count
inline size_t take_word(uint64_t bits, size_t kq, size_t t, const double* __restrict ds,
                        uint32_t* __restrict sel, double* __restrict sel_ds) {
  for (; bits != 0; bits &= bits - 1) {
    const size_t k = kq + static_cast<size_t>(__builtin_ctzll(bits));
    sel[t] = static_cast<uint32_t>(k);
    sel_ds[t] = ds[k];
    ++t;
  }
  return t;
}

size_t scan_touching_masked(size_t k0, size_t n, const uint32_t* __restrict owner,
                            const uint32_t* __restrict col, const double* __restrict x,
                            const double* __restrict y, const double* __restrict R,
                            double* __restrict ds, const HeldBits& held,
                            uint32_t* __restrict sel, double* __restrict sel_ds) {
  // the entries of each word of 64 (entries 64 w .. 64 w + 63; the first
  // and last words may be the scan's in part) tested into its bits, with
  // no store whose place waits on a test, then the touching ones taken
  // from its set bits
  size_t t = 0;
  for (size_t k = k0, end = k0 + n; k < end;) {
    const size_t base = k & ~size_t{63}, lo = k - base, hi = std::min<size_t>(64, end - base);
    const uint64_t bits = test_into_word(base, lo, hi, owner, col, x, y, R);
    t = take_word(bits, base, t, ds, sel, sel_ds);
    settle_word(bits, base, lo, hi, ds, held);
    k = base + hi;
  }
  return t;
}
}  // namespace

#if defined(__x86_64__) && !defined(HOPPER_NO_CLONES)
#define HOPPER_SCAN_VECTOR 1
namespace {
// the words of 64 entries, the entries tested four at a time: each grain's
// coordinate loaded alone, two to a half of the vector (the row grains too:
// a masked load of a run and a permute was slower on the AVX2 processor
// measured)
__attribute__((target("avx2"), always_inline)) inline __m256d four(const double* v, uint32_t a,
                                                                   uint32_t b, uint32_t c,
                                                                   uint32_t d) {
  return _mm256_set_m128d(_mm_loadh_pd(_mm_load_sd(v + c), v + d),
                          _mm_loadh_pd(_mm_load_sd(v + a), v + b));
}

__attribute__((target("avx2"))) size_t scan_avx2(
    size_t k0, size_t n, const uint32_t* __restrict owner, const uint32_t* __restrict col,
    const double* __restrict x, const double* __restrict y, const double* __restrict R,
    double* __restrict ds, const HeldBits& held, uint32_t* __restrict sel,
    double* __restrict sel_ds) {
  size_t t = 0;
  for (size_t k = k0, end = k0 + n; k < end;) {
    const size_t kq = k & ~size_t{63}, lo = k - kq, hi = std::min<size_t>(64, end - kq);
    uint64_t bits = 0;
    size_t q = lo;
    for (; q + 4 <= hi; q += 4) {
      const size_t kk = kq + q;
      const uint32_t i0 = owner[kk], i1 = owner[kk + 1], i2 = owner[kk + 2], i3 = owner[kk + 3];
      const uint32_t j0 = col[kk], j1 = col[kk + 1], j2 = col[kk + 2], j3 = col[kk + 3];
      const __m256d dx = _mm256_sub_pd(four(x, j0, j1, j2, j3), four(x, i0, i1, i2, i3));
      const __m256d dy = _mm256_sub_pd(four(y, j0, j1, j2, j3), four(y, i0, i1, i2, i3));
      const __m256d r = _mm256_loadu_pd(R + kk);
      const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
      // !(d2 >= r²): "not greater or equal", true where unordered too
      const int touch = _mm256_movemask_pd(_mm256_cmp_pd(d2, _mm256_mul_pd(r, r), _CMP_NGE_UQ));
      bits |= static_cast<uint64_t>(touch) << q;
    }
    bits |= test_into_word(kq, q, hi, owner, col, x, y, R);
    t = take_word(bits, kq, t, ds, sel, sel_ds);
    settle_word(bits, kq, lo, hi, ds, held);
    k = kq + hi;
  }
  return t;
}

__attribute__((target("avx512f,avx512vl"))) size_t scan_avx512(
    size_t k0, size_t n, const uint32_t* __restrict owner, const uint32_t* __restrict col,
    const double* __restrict x, const double* __restrict y, const double* __restrict R,
    double* __restrict ds, const HeldBits& held, uint32_t* __restrict sel,
    double* __restrict sel_ds) {
  size_t t = 0;
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512d zero = _mm512_setzero_pd();
  // in runs of 256 entries: eight at a time, the touching ones appended
  // as each eight is tested, its mask kept as a byte of the run's bits
  // (bit q: entry kr + q; x86-64 is little-endian, so byte g holds bits
  // 8 g .. 8 g + 7), the last few one at a time; then the run's bits
  // put in the list's words, the springs of the contacts ended cleared
  // (settle_word). (Words of 64 tested one after the other, their bits put
  // as each was done, ran at 0.95 × this speed in BM_PairScan on the
  // AVX-512 processor measured: docs/performance.md)
  for (size_t r0 = 0; r0 < n; r0 += 256) {
    const size_t rn = std::min<size_t>(256, n - r0), kr = k0 + r0;
    uint64_t run[5] = {0, 0, 0, 0, 0};
    uint8_t* mk = reinterpret_cast<uint8_t*>(run);
    size_t q = 0;
    for (; q + 8 <= rn; q += 8) {
      const size_t kk = kr + q;
      const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(owner + kk));
      const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(col + kk));
      // the row grains: ascending, eight entries mostly over a few rows,
      // so loaded as one run of at most eight grains and permuted into
      // place; the partners gathered
      const uint32_t i0 = owner[kk], span = owner[kk + 7] - i0;
      __m512d xi, yi;
      if (span < 8) {
        const __mmask8 rr = static_cast<__mmask8>((2u << span) - 1u);
        // (the masked forms throughout: GCC 12's plain ones read an
        // undefined source)
        const __m512i to = _mm512_maskz_cvtepu32_epi64(
            0xFF, _mm256_sub_epi32(vi, _mm256_set1_epi32(static_cast<int>(i0))));
        xi = _mm512_maskz_permutexvar_pd(0xFF, to, _mm512_maskz_loadu_pd(rr, x + i0));
        yi = _mm512_maskz_permutexvar_pd(0xFF, to, _mm512_maskz_loadu_pd(rr, y + i0));
      } else {
        xi = _mm512_mask_i32gather_pd(zero, 0xFF, vi, x, 8);
        yi = _mm512_mask_i32gather_pd(zero, 0xFF, vi, y, 8);
      }
      const __m512d xj = _mm512_mask_i32gather_pd(zero, 0xFF, vj, x, 8);
      const __m512d yj = _mm512_mask_i32gather_pd(zero, 0xFF, vj, y, 8);
      const __m512d dx = _mm512_sub_pd(xj, xi), dy = _mm512_sub_pd(yj, yi);
      const __m512d r = _mm512_loadu_pd(R + kk);
      const __m512d d2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
      // !(d2 >= r²): "not greater or equal", true where unordered too
      const __mmask8 m = _mm512_cmp_pd_mask(d2, _mm512_mul_pd(r, r), _CMP_NGE_UQ);
      // (all eight springs loaded, those of the touching ones kept: the
      // lists this path takes stay in the caches)
      const __m512d s = _mm512_loadu_pd(ds + kk);
      const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(kk)), lane);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(sel + t),
                          _mm256_maskz_compress_epi32(m, idx));
      _mm512_storeu_pd(sel_ds + t, _mm512_maskz_compress_pd(m, s));
      t += static_cast<size_t>(__builtin_popcount(m));
      mk[q / 8] = m;
    }
    // the last few one at a time, into the run's bits
    for (; q < rn; ++q) {
      const size_t k = kr + q;
      const uint32_t i = owner[k], j = col[k];
      const double dx = x[j] - x[i], dy = y[j] - y[i], rr = R[k];
      const bool touch = !(dx * dx + dy * dy >= rr * rr);
      sel[t] = static_cast<uint32_t>(k);
      sel_ds[t] = ds[k];
      t += touch;
      run[q / 64] |= static_cast<uint64_t>(touch) << (q % 64);
    }
    // the run's bits word by word of the list's words
    for (size_t k = kr, end = kr + rn; k < end;) {
      const size_t kq = k & ~size_t{63}, lo = k - kq, hi = std::min<size_t>(64, end - kq);
      const size_t off = k - kr, w = off / 64, b = off % 64;
      uint64_t bits = run[w] >> b;
      if (b != 0) bits |= run[w + 1] << (64 - b);
      bits = (bits << lo) & bits_from_to(lo, hi);
      settle_word(bits, kq, lo, hi, ds, held);
      k = kq + hi;
    }
  }
  return t;
}
const bool g_avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
const bool g_avx2 = __builtin_cpu_supports("avx2");
}  // namespace
#endif

bool scan_path_supported(ScanPath path) {
  switch (path) {
    case ScanPath::kWords:
      return true;
#if defined(HOPPER_SCAN_VECTOR)
    case ScanPath::kAvx2:
      return g_avx2;
    case ScanPath::kAvx512:
      return g_avx512;
#else
    case ScanPath::kAvx2:
    case ScanPath::kAvx512:
      return false;
#endif
  }
  return false;
}

const char* scan_path_name(ScanPath path) {
  switch (path) {
    case ScanPath::kWords:
      return "64 a word";
    case ScanPath::kAvx2:
      return "64 a word, AVX2";
    case ScanPath::kAvx512:
      return "AVX-512";
  }
  return "?";
}

ScanPath scan_touching_path(size_t grains) {
  if (grains <= kScanVectorMaxGrains && scan_path_supported(ScanPath::kAvx512))
    return ScanPath::kAvx512;
  if (scan_path_supported(ScanPath::kAvx2)) return ScanPath::kAvx2;
  return ScanPath::kWords;
}

namespace {
// the scan on a path this processor and build take
size_t scan_on(ScanPath path, size_t k0, size_t n, const uint32_t* owner, const uint32_t* col,
               const double* x, const double* y, const double* R, double* ds, const HeldBits& held,
               uint32_t* sel, double* sel_ds) {
  switch (path) {
#if defined(HOPPER_SCAN_VECTOR)
    case ScanPath::kAvx512:
      return scan_avx512(k0, n, owner, col, x, y, R, ds, held, sel, sel_ds);
    case ScanPath::kAvx2:
      return scan_avx2(k0, n, owner, col, x, y, R, ds, held, sel, sel_ds);
#endif
    default:
      return scan_touching_masked(k0, n, owner, col, x, y, R, ds, held, sel, sel_ds);
  }
}
}  // namespace

size_t scan_touching_on(ScanPath path, size_t k0, size_t n, const uint32_t* owner,
                        const uint32_t* col, const double* x, const double* y, const double* R,
                        double* ds, const HeldBits& held, uint32_t* sel, double* sel_ds) {
  if (!scan_path_supported(path))
    throw std::invalid_argument(std::string("pair scan path ") + scan_path_name(path) +
                                ": not supported by this processor or build");
  return scan_on(path, k0, n, owner, col, x, y, R, ds, held, sel, sel_ds);
}

size_t scan_touching(size_t grains, size_t k0, size_t n, const uint32_t* owner, const uint32_t* col,
                     const double* x, const double* y, const double* R, double* ds, const HeldBits& held,
                     uint32_t* sel, double* sel_ds) {
  return scan_on(scan_touching_path(grains), k0, n, owner, col, x, y, R, ds, held, sel, sel_ds);
}

}  // namespace hopper
