// firmware/front_vec.hpp — HC_VEC: AVX-512 / AVX2 clones of the vision front end's hot loops on x86-64, plain code elsewhere (private to firmware/src).
#pragma once

// target_clones builds each marked kernel three times (x86-64-v4 = AVX-512 F/BW/DQ/VL, AVX2, and
// baseline) and picks one at load time; ARM builds (rpi4: NEON at -O2/-O3) and sanitizer builds
// use the plain function. All integer: every clone gives the same output (checked on the golden
// comparison; valgrind, which has no AVX-512, runs the AVX2 clone).
//
// HC_V4 marks a kernel written for twice the lanes (512-bit vectors), built for x86-64-v4 only and
// called when hc_cpu_has_v4() (GCC lowers 512-bit vectors badly for AVX2 and NEON, so those keep
// the 256-bit kernel). HC_HAVE_V4 is 0 where there is no such build.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define HC_VEC __attribute__((target_clones("arch=x86-64-v4", "avx2", "default"), noinline))
#define HC_HAVE_V4 1
#define HC_V4 __attribute__((target("arch=x86-64-v4"), noinline))
inline bool hc_cpu_has_v4() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512cd");
}
#else
#define HC_VEC __attribute__((noinline))
#define HC_HAVE_V4 0
inline bool hc_cpu_has_v4() { return false; }
#endif
