// firmware/front_vec.hpp — HC_VEC: AVX2 clones of the vision front end's hot loops on x86-64, plain code elsewhere (private to firmware/src).
#pragma once

// target_clones builds each marked kernel twice (AVX2 and baseline) and picks one at load time;
// ARM builds (rpi4: NEON at -O2/-O3) and sanitizer builds use the plain function.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define HC_VEC __attribute__((target_clones("avx2", "default"), noinline))
#else
#define HC_VEC __attribute__((noinline))
#endif
