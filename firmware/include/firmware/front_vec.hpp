// firmware/front_vec.hpp — HC_VEC: AVX-512 / AVX2 clones of the vision front end's hot loops on x86-64, plain code elsewhere (private to firmware/src).
#pragma once

// target_clones builds each marked kernel three times (x86-64-v4 = AVX-512 F/BW/DQ/VL, AVX2, and
// baseline) and picks one at load time; ARM builds (rpi4: NEON at -O2/-O3) and sanitizer builds
// use the plain function. All integer: every clone gives the same output (checked on the golden
// comparison; valgrind, which has no AVX-512, runs the AVX2 clone).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define HC_VEC __attribute__((target_clones("arch=x86-64-v4", "avx2", "default"), noinline))
#else
#define HC_VEC __attribute__((noinline))
#endif
