// HOPPER_CLONES: a function compiled three times, for AVX-512 (x86-64-v4),
// for AVX2 and for the baseline x86-64, the loader picking the clone the
// processor runs. The results are the same bits on each: the same IEEE
// operations on the same values (-ffp-contract=off: no fused multiply-adds). No clones under the
// sanitizers (their resolver runs before the sanitizer's runtime is up) or
// away from x86-64.
#pragma once

#if defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
#define HOPPER_NO_CLONES 1
#endif
#endif
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__) || !defined(__x86_64__)
#define HOPPER_NO_CLONES 1
#endif

#if defined(HOPPER_NO_CLONES)
#define HOPPER_CLONES
#else
#define HOPPER_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#endif
